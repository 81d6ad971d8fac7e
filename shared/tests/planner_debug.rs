//! Temporary: prints plans for PLAN_TEXTS (one per line).
#[test]
fn debug_print() {
    let Ok(texts) = std::env::var("PLAN_TEXTS") else {
        return;
    };
    for t in texts.lines() {
        match interdreamer_core::plan::plan_builtin(t) {
            Ok(p) => eprintln!("{t}\n  {}", p.to_json(false)),
            Err(e) => eprintln!("{t}\n  ERR {e}"),
        }
    }
}
