//! The contact-map database decoder (served by `/api/retrieval`, read by the page).
#![no_main]

use interdreamer_core::retrieval::ContactMapDb;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(db) = ContactMapDb::decode(data) {
        let bytes = db.encode().expect("a decoded database encodes");
        let again = ContactMapDb::decode(&bytes).expect("an encoded database decodes");
        assert_eq!(again.fingerprint().ok(), db.fingerprint().ok());
    }
});
