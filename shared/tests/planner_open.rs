//! Open text: sentences without an object become plans of the body alone, unknown verbs and
//! second objects are named in the plan instead of silently dropped, the explicit wins over a
//! default, the formats stay readable across versions, and the wide development set is scored.

use interdreamer_core::plan::{
    Action, BodyPart, Movement, OLDEST_PLAN_VERSION, PLAN_VERSION, Plan, PlanError, evaluate_jsonl,
    meaning, parse_eval_jsonl, parse_llm_response, plan_builtin,
};

const WIDE: &str = include_str!("../src/plan/eval_wide.jsonl");

fn moves(plan: &Plan) -> Vec<Movement> {
    plan.actions
        .iter()
        .filter_map(|a| match a {
            Action::Move { movement, .. } => Some(*movement),
            _ => None,
        })
        .collect()
}

#[test]
fn sentences_about_the_body_alone_have_no_object_and_move_the_body() {
    for (text, expected) in [
        ("a person is dancing happily", Movement::Dance),
        ("someone does jumping jacks", Movement::JumpingJacks),
        ("the woman claps her hands three times", Movement::Clap),
        ("a man bows to the audience", Movement::Bow),
        ("a kid squats down twice", Movement::Squat),
        ("a person kneels down", Movement::Kneel),
        ("he crouches", Movement::Crouch),
        ("a person sits down on the floor", Movement::SitOnFloor),
        ("someone lies down on the ground", Movement::LieOnFloor),
        (
            "a person punches the air with the right fist",
            Movement::Punch,
        ),
        ("a boxer kicks the air", Movement::Kick),
        ("a person looks around", Movement::LookAround),
        ("someone stretches", Movement::Stretch),
        ("a person jogs in place", Movement::JogInPlace),
        ("she salutes", Movement::Salute),
        ("a person shrugs", Movement::Shrug),
        ("a man jumps forward", Movement::Jump),
        ("a person hops on one foot", Movement::Hop),
    ] {
        let plan = plan_builtin(text).expect(text);
        assert_eq!(plan.object, None, "{text}: {plan:?}");
        assert!(plan.body_parts.is_empty(), "{text}");
        assert!(
            moves(&plan).contains(&expected),
            "{text}: {:?}",
            plan.actions
        );
        assert!(plan.actions.iter().all(|a| !a.needs_object()), "{text}");
        assert!(plan.validate().is_ok());
    }
}

#[test]
fn a_wave_at_someone_is_a_wave_with_the_named_hand_not_a_shaken_object() {
    let plan = plan_builtin("a person waves at the camera with the left hand").expect("plans");
    assert_eq!(plan.object, None);
    assert!(matches!(
        plan.actions.as_slice(),
        [Action::Move {
            movement: Movement::Wave,
            side: Some(interdreamer_core::plan::Side::Left),
            ..
        }]
    ));
    // Waving a held object is still shaking it.
    let plan = plan_builtin("a person waves the mop around").expect("plans");
    assert_eq!(plan.object.as_deref(), Some("mop"));
}

#[test]
fn walking_styles_set_the_pace_and_keep_the_direction() {
    use interdreamer_core::plan::{Direction, Pace};
    for (text, pace, direction) in [
        (
            "a person walks slowly forward",
            Some(Pace::Slow),
            Direction::Forward,
        ),
        ("someone jogs to the left", Some(Pace::Jog), Direction::Left),
        (
            "a man runs forward 5 metres",
            Some(Pace::Run),
            Direction::Forward,
        ),
        (
            "a person walks briskly backwards",
            Some(Pace::Brisk),
            Direction::Backward,
        ),
        ("a person walks sideways", None, Direction::Right),
    ] {
        let plan = plan_builtin(text).expect(text);
        assert_eq!(plan.object, None, "{text}");
        let walk = plan
            .actions
            .iter()
            .find_map(|a| match a {
                Action::Walk {
                    pace, direction, ..
                } => Some((*pace, *direction)),
                _ => None,
            })
            .expect(text);
        assert_eq!(walk, (pace, direction), "{text}");
    }
}

#[test]
fn objects_only_passed_or_pointed_at_are_listed_as_ignored() {
    for text in [
        "a person points at the chair",
        "someone jogs past the square table",
    ] {
        let plan = plan_builtin(text).expect(text);
        assert_eq!(plan.object, None, "{text}");
        assert_eq!(plan.ignored.len(), 1, "{text}: {:?}", plan.ignored);
        assert!(plan.ignored[0].reason.contains("not touched"), "{text}");
    }
}

#[test]
fn a_second_object_is_named_as_ignored_not_dropped() {
    let plan = plan_builtin("a person stacks the tiny box on the toolbox").expect("plans");
    assert_eq!(plan.object.as_deref(), Some("boxtiny"));
    let toolbox = plan
        .ignored
        .iter()
        .find(|i| i.phrase.contains("toolbox"))
        .unwrap_or_else(|| panic!("the toolbox is not listed: {:?}", plan.ignored));
    assert!(toolbox.reason.contains("another object"), "{toolbox:?}");
    assert!(
        plan.interpretations
            .iter()
            .any(|i| i.phrase == "stacks" && i.meaning == "put_down"),
        "{:?}",
        plan.interpretations
    );
}

#[test]
fn synonyms_are_reported_as_interpretations_and_plain_verbs_are_not() {
    let plan =
        plan_builtin("a person hoists the large box and lugs it to the left").expect("plans");
    let read: Vec<(&str, &str)> = plan
        .interpretations
        .iter()
        .map(|i| (i.phrase.as_str(), i.meaning.as_str()))
        .collect();
    assert!(read.contains(&("hoists", "pick_up")), "{read:?}");
    assert!(read.contains(&("lugs", "carry")), "{read:?}");
    let plain =
        plan_builtin("a person picks up the large box and carries it to the left").expect("plans");
    assert!(
        plain.interpretations.is_empty(),
        "{:?}",
        plain.interpretations
    );
}

#[test]
fn an_unknown_verb_about_a_person_still_animates_and_says_it_was_not_acted_out() {
    let plan = plan_builtin("a person zorbles the small box").expect("not a dead end");
    assert_eq!(plan.object.as_deref(), Some("boxsmall"));
    assert_eq!(
        plan.actions.first(),
        Some(&Action::Approach { duration_s: None })
    );
    assert!(
        plan.ignored
            .iter()
            .any(|i| i.phrase == "zorbles" && i.reason.contains("unknown verb")),
        "{:?}",
        plan.ignored
    );
    // An exercise named with "do" is a noun, not a verb and its particle ("push" "ups").
    let exercise = plan_builtin("a man does push-ups on the floor").unwrap();
    assert_eq!(exercise.object, None);
    assert!(
        exercise
            .ignored
            .iter()
            .any(|i| i.phrase == "does pushups" && i.reason.contains("no step")),
        "{:?}",
        exercise.ignored
    );
    let alone = plan_builtin("someone cartwheels").expect("not a dead end");
    assert_eq!(alone.object, None);
    assert!(matches!(alone.actions.as_slice(), [Action::Idle { .. }]));
    assert_eq!(alone.ignored.len(), 1);
}

#[test]
fn a_verb_the_lexicon_lacks_is_read_by_meaning_with_its_similarity() {
    // WordNet verbs the lexicon does not list, read through the distilled encoder table.
    for (text, step) in [
        ("a person hurdles the small box", "jump"),
        ("a person waltzes around", "dance"),
        ("someone clomps forward", "walk"),
        ("the man bashes the box with his foot", "kick"),
    ] {
        let plan = plan_builtin(text).unwrap();
        let read = plan
            .interpretations
            .iter()
            .find(|i| i.similarity.is_some())
            .unwrap_or_else(|| panic!("{text}: {:?}", plan.interpretations));
        assert!(
            read.similarity
                .is_some_and(|s| (meaning::MIN_SIMILARITY - 0.005..=1.0).contains(&s)),
            "{text}: {read:?}"
        );
        assert!(read.meaning.contains(step), "{text}: {read:?}");
        assert!(
            plan.ignored
                .iter()
                .all(|i| !i.phrase.contains(&read.phrase))
        );
    }
    // A verb whose nearest step is not close enough is named with it, and not acted out.
    let plan = plan_builtin("a person eats").unwrap();
    assert!(matches!(plan.actions.as_slice(), [Action::Idle { .. }]));
    let eats = plan.ignored.iter().find(|i| i.phrase == "eats").unwrap();
    assert!(
        eats.reason.contains("nearest step") && eats.reason.contains("similarity"),
        "{eats:?}"
    );
}

#[test]
fn text_that_describes_no_person_acting_is_still_an_error_that_says_what_works() {
    for text in ["asdf qwer zxcv", "der Mann hebt die Kiste", "???"] {
        match plan_builtin(text) {
            Err(PlanError::NotADescription(why)) => {
                assert!(why.contains("a person picks up the box"), "{text}: {why}")
            }
            other => panic!("{text}: {other:?}"),
        }
    }
}

#[test]
fn the_explicit_wins_over_the_default() {
    let first = |text: &str| plan_builtin(text).expect(text).body_parts;
    // A placement names where the object ends up; the hands grab it first.
    assert_eq!(
        first("a woman puts the backpack on her head"),
        vec![BodyPart::LeftHand, BodyPart::RightHand]
    );
    assert_eq!(
        first("a person puts on the backpack"),
        vec![BodyPart::LeftHand, BodyPart::RightHand]
    );
    // A hand-over starts in the giving hand.
    assert_eq!(
        first("a kid passes the basketball from the right hand to the left hand"),
        vec![BodyPart::RightHand]
    );
    // A named shoulder or hip touches first, even when the hands come in later.
    assert_eq!(
        first(
            "a person bumps the clothes stand with the right shoulder and then steadies it with both hands"
        ),
        vec![BodyPart::RightShoulder]
    );
    assert_eq!(
        first("a person bumps the small table with their hip"),
        vec![BodyPart::Pelvis]
    );
    // The tool is acted on, not the surface it works on.
    let plan = plan_builtin("someone hoovers the rug with the vacuum cleaner").expect("plans");
    assert_eq!(plan.object.as_deref(), Some("vacuum"));
    let plan = plan_builtin("a person scrubs the square table").expect("plans");
    assert_eq!(plan.object.as_deref(), Some("tablesquare"));
    assert!(
        plan.actions
            .iter()
            .all(|a| !matches!(a, Action::PickUp { .. })),
        "a table is scrubbed, not lifted: {:?}",
        plan.actions
    );
}

#[test]
fn clothes_and_own_body_parts_are_not_objects() {
    let plan = plan_builtin("a man wearing a blue shirt kicks the basketball with his left foot")
        .expect("plans");
    assert_eq!(plan.body_parts, vec![BodyPart::LeftFoot]);
    assert!(
        plan.actions.iter().all(|a| a.kind() != "wear"),
        "{:?}",
        plan.actions
    );
    let plan = plan_builtin("the woman raises both hands in the air").expect("plans");
    assert_eq!(plan.object, None);
    assert_eq!(moves(&plan), vec![Movement::Stretch]);
}

#[test]
fn walking_with_an_object_carries_it() {
    let plan =
        plan_builtin("the person walks to the front door with the backpack in the left hand")
            .expect("plans");
    assert_eq!(plan.object.as_deref(), Some("backpack"));
    assert_eq!(plan.body_parts, vec![BodyPart::LeftHand]);
    assert!(
        plan.actions.iter().any(|a| a.kind() == "carry"),
        "{:?}",
        plan.actions
    );
    // Walking past it is not carrying it.
    let plan = plan_builtin("a person walks past the backpack").expect("plans");
    assert_eq!(plan.object, None);
}

#[test]
fn a_misspelt_object_is_still_found() {
    let plan = plan_builtin("the man lugs the sutcase with his left hand").expect("plans");
    assert_eq!(plan.object.as_deref(), Some("suitcase"));
}

#[test]
fn plans_without_an_object_round_trip_and_reject_steps_that_need_one() {
    let plan = plan_builtin("a person dances and then sits on the floor").expect("plans");
    let json = plan.to_json(false);
    assert!(json.contains("\"object\":null"), "{json}");
    assert_eq!(Plan::from_json(&json), Ok(plan.clone()));
    let mut bad = plan.clone();
    bad.actions.push(Action::PutDown { duration_s: None });
    assert!(matches!(
        bad.validate(),
        Err(PlanError::InvalidAction { reason, .. }) if reason.contains("needs an object")
    ));
    let mut bad = plan;
    bad.body_parts = vec![BodyPart::Pelvis];
    assert!(bad.validate().is_err());
}

#[test]
fn version_1_plans_still_read_and_must_name_an_object() {
    assert_eq!(OLDEST_PLAN_VERSION, 1);
    assert_eq!(PLAN_VERSION, 2);
    let v1 = r#"{"version":1,"object":"boxsmall","body_parts":["right_hand"],"rewritten":"a person picks up an object","actions":[{"type":"approach"},{"type":"pick_up","hands":"right"}],"reasoning":[],"planner":{"kind":"builtin"}}"#;
    let plan = Plan::from_json(v1).expect("a version 1 plan reads");
    assert_eq!(plan.object.as_deref(), Some("boxsmall"));
    assert!(plan.interpretations.is_empty() && plan.ignored.is_empty());
    let v1_without = v1
        .replace("\"boxsmall\"", "null")
        .replace("[\"right_hand\"]", "[]")
        .replace(
            r#"[{"type":"approach"},{"type":"pick_up","hands":"right"}]"#,
            r#"[{"type":"idle","duration_s":1}]"#,
        );
    assert!(Plan::from_json(&v1_without).is_err());
    assert!(Plan::from_json(&v1_without.replace("\"version\":1", "\"version\":2")).is_ok());
    assert!(Plan::from_json(&v1.replace("\"version\":1", "\"version\":3")).is_err());
}

#[test]
fn the_llm_parser_reads_plans_of_the_body_alone_with_their_notes() {
    let answer = r#"{"reasoning":["Nothing is touched."],"object":null,"body_parts":[],"rewritten":"a person waves with the right hand.","actions":[{"type":"move","move":"wave","side":"right","count":2}],"interpretations":[{"phrase":"greets","meaning":"wave","similarity":0.8}],"ignored":[{"phrase":"the crowd","reason":"not an object"}]}"#;
    let plan = parse_llm_response(answer).expect("parses");
    assert_eq!(plan.object, None);
    assert_eq!(plan.interpretations.len(), 1);
    assert_eq!(plan.ignored.len(), 1);
    // An object step in a plan without an object, or a similarity out of range, is refused.
    let bad = answer.replace(
        r#"{"type":"move","move":"wave","side":"right","count":2}"#,
        r#"{"type":"pick_up","hands":"both"}"#,
    );
    assert!(parse_llm_response(&bad).is_err());
    assert!(parse_llm_response(&answer.replace("0.8", "1.7")).is_err());
    assert!(
        parse_llm_response(&answer.replace("\"wave\",\"side\"", "\"moonwalk\",\"side\"")).is_err()
    );
}

#[test]
fn eval_lines_with_no_object_are_scored_and_errors_are_counted() {
    let data = concat!(
        r#"{"text": "a person is dancing", "object": [null], "parts": [[]], "ambiguous": false}"#,
        "\n",
        r#"{"text": "a person picks up the small box with the right hand", "object": ["boxsmall"], "parts": [["right_hand"]], "ambiguous": false}"#,
        "\n",
        r#"{"text": "a person waves", "object": ["boxsmall"], "parts": [["right_hand"]], "ambiguous": false}"#,
        "\n",
        r#"{"text": "", "object": [null], "parts": [[]], "ambiguous": false}"#,
        "\n"
    );
    let report = evaluate_jsonl(data, plan_builtin).expect("scores");
    let s = report.scores;
    assert_eq!(s.n, 4);
    assert_eq!(s.hard_errors, 1, "the empty line is an error");
    assert!((s.q1_acc - 0.5).abs() < 1e-9, "{s:?}");
    assert!((s.q2_acc - 0.5).abs() < 1e-9, "{s:?}");
    // The object null goes with an empty part set; an object may be untouched (jumped over).
    let touched =
        r#"{"text": "x", "object": [null], "parts": [["left_hand"]], "ambiguous": false}"#;
    assert!(parse_eval_jsonl(touched).is_err());
    let untouched = r#"{"text": "x", "object": ["boxsmall"], "parts": [[]], "ambiguous": false}"#;
    assert!(parse_eval_jsonl(untouched).is_ok());
}

#[test]
fn the_wide_development_set_is_scored_against_the_papers_gpt4_figures() {
    let lines = parse_eval_jsonl(WIDE).expect("the wide set parses");
    assert!(lines.len() >= 250, "{} lines", lines.len());
    let no_object = lines.iter().filter(|l| l.object.contains(&None)).count();
    assert!(no_object >= 50, "{no_object} lines without an object");
    let report = evaluate_jsonl(WIDE, plan_builtin).expect("scores");
    let s = report.scores;
    assert_eq!(s.hard_errors, 0, "{s:?}");
    // The paper's GPT-4 (Table 2): Q1 0.801, Q1* 0.997, Q2 0.703, Q2* 0.964. Q1* on this set
    // stays below it (docs/planner.md lists the lines it misses).
    assert!(s.q1_acc >= 0.801 && s.q2_acc >= 0.703, "{s:?}");
    assert!(s.q2_acc_star >= 0.964, "{s:?}");
    assert!(s.q1_acc_star >= 0.98, "{s:?}");
}

#[test]
fn an_action_named_by_a_noun_after_a_light_verb_is_acted_out_and_listed() {
    for (text, movement, phrase) in [
        ("someone takes a bow", Movement::Bow, "takes a bow"),
        (
            "she breaks into a little dance",
            Movement::Dance,
            "breaks into a little dance",
        ),
        (
            "a person does a few squats",
            Movement::Squat,
            "does a few squats",
        ),
        ("the man gives a wave", Movement::Wave, "gives a wave"),
        (
            "a person does a couple of jumping jacks",
            Movement::JumpingJacks,
            "does a couple of jumping jacks",
        ),
    ] {
        let plan = plan_builtin(text).unwrap();
        assert_eq!(plan.object, None, "{text}");
        assert_eq!(moves(&plan), [movement], "{text}: {:?}", plan.actions);
        let i = plan
            .interpretations
            .iter()
            .find(|i| i.phrase == phrase)
            .unwrap_or_else(|| panic!("{text}: {:?}", plan.interpretations));
        // The lexicon knows the noun as a verb: nothing to measure.
        assert_eq!(i.similarity, None, "{text}");
        assert!(plan.ignored.is_empty(), "{text}: {:?}", plan.ignored);
    }
    // A noun the lexicon lacks is read by meaning (the verb table's "waltz"), with its
    // similarity; one too far is listed as ignored with the nearest step named.
    let plan = plan_builtin("a person does a waltz").unwrap();
    assert_eq!(moves(&plan), [Movement::Dance]);
    let i = &plan.interpretations[0];
    assert_eq!(i.phrase, "does a waltz");
    assert!(i.similarity.is_some_and(|s| s >= 0.7), "{i:?}");
    let plan = plan_builtin("a person does a cartwheel").unwrap();
    assert!(moves(&plan).is_empty());
    let ignored = &plan.ignored[0];
    assert_eq!(ignored.phrase, "does a cartwheel");
    assert!(
        ignored.reason.contains("nearest step"),
        "{}",
        ignored.reason
    );
    // A light verb's own gloss never stands in ("practices" reads as carrying in WordNet).
    let plan = plan_builtin("the man practices tai chi").unwrap();
    assert_eq!(plan.object, None);
    assert!(
        plan.interpretations.is_empty(),
        "{:?}",
        plan.interpretations
    );
}

#[test]
fn a_light_verb_before_a_verb_is_left_alone_and_a_stretch_is_never_dropped() {
    // "having lifted it": the lift stays a pick-up before the shoulder.
    let plan = plan_builtin(
        "The man carries the yoga mat on his right shoulder, having lifted it with both hands.",
    )
    .unwrap();
    let kinds: Vec<&str> = plan.actions.iter().map(|a| a.kind()).collect();
    assert_eq!(kinds, ["approach", "pick_up", "put_on_shoulder"]);
    // A stretch with nothing to lie on is the body's own, before or after an object step.
    for text in [
        "a person stretches and then sits on the stool",
        "a person does some stretches and then sits on the stool",
    ] {
        let plan = plan_builtin(text).unwrap();
        assert_eq!(moves(&plan), [Movement::Stretch], "{text}");
        assert_eq!(
            plan.actions.last().map(|a| a.kind()),
            Some("sit_on"),
            "{text}"
        );
    }
}

#[test]
fn a_jump_over_a_low_object_places_it_and_a_tall_one_says_why_not() {
    for (text, object) in [
        ("a person jumps over the small box", "boxsmall"),
        ("someone leaps over the stool", "stool"),
        ("a person hurdles the basketball", "basketball"),
    ] {
        let plan = plan_builtin(text).unwrap();
        assert_eq!(plan.object.as_deref(), Some(object), "{text}");
        assert_eq!(
            plan.actions,
            [Action::JumpOver { duration_s: None }],
            "{text}"
        );
        assert!(
            plan.body_parts.is_empty() && plan.ignored.is_empty(),
            "{text}: {plan:?}"
        );
        plan.validate().unwrap();
    }
    // "it" is the object named before.
    let plan = plan_builtin("a person walks to the small box and jumps over it").unwrap();
    let kinds: Vec<&str> = plan.actions.iter().map(|a| a.kind()).collect();
    assert_eq!(kinds, ["approach", "jump_over"]);
    // A chair is too tall: the person jumps, and the plan says why the chair is not placed.
    let plan = plan_builtin("a person jumps over the chair").unwrap();
    assert_eq!(plan.object, None);
    assert_eq!(moves(&plan), [Movement::Jump]);
    assert!(
        plan.ignored[0].reason.starts_with("too tall to jump over"),
        "{:?}",
        plan.ignored
    );
    // An object plan with a step that touches it still needs its first contact.
    let mut touching = plan_builtin("a person kicks the basketball").unwrap();
    touching.body_parts.clear();
    assert!(touching.validate().is_err());
}

#[test]
fn a_jump_over_a_tall_object_is_refused_in_any_plan() {
    // An LLM's plan is held to the same rule as the built-in planner's.
    let mut plan = plan_builtin("a person jumps over the stool").unwrap();
    plan.object = Some("chairwood".to_string());
    let err = plan.validate().unwrap_err().to_string();
    assert!(err.contains("jump_over needs an object at most"), "{err}");
}

#[test]
fn the_hand_named_first_is_the_first_contact_when_a_later_grip_follows() {
    for text in [
        "a person drags the chair with the left hand and later switches to both hands",
        "someone pushes the small box with the left hand, then with both hands",
    ] {
        let plan = plan_builtin(text).unwrap();
        assert_eq!(plan.body_parts, [BodyPart::LeftHand], "{text}");
    }
    // Two hands named together are both, and a sequence word before any hand changes nothing.
    let plan = plan_builtin("a person lifts the small box with the left and right hands").unwrap();
    assert_eq!(plan.body_parts, [BodyPart::LeftHand, BodyPart::RightHand]);
    let plan =
        plan_builtin("a person walks, then lifts the small box with the right hand").unwrap();
    assert_eq!(plan.body_parts, [BodyPart::RightHand]);
}

#[test]
fn a_walk_with_the_object_on_the_head_or_a_shoulder_puts_it_there_first() {
    let plan =
        plan_builtin("the woman walks forward slowly with the tiny box on her head").unwrap();
    let kinds: Vec<&str> = plan.actions.iter().map(|a| a.kind()).collect();
    assert_eq!(kinds, ["approach", "balance_on_head", "carry"]);
    let plan = plan_builtin(
        "a person walks three steps to the left with the yoga mat on his right shoulder",
    )
    .unwrap();
    let kinds: Vec<&str> = plan.actions.iter().map(|a| a.kind()).collect();
    assert_eq!(kinds, ["approach", "put_on_shoulder", "carry"]);
    assert!(matches!(
        plan.actions[1],
        Action::PutOnShoulder {
            side: interdreamer_core::plan::Side::Right,
            ..
        }
    ));
    assert!(matches!(
        plan.actions[2],
        Action::Carry {
            direction: interdreamer_core::plan::Direction::Left,
            ..
        }
    ));
    // "balanced on her head" after the object of "with" is the state the walk keeps: put there
    // first, then carried.
    let plan =
        plan_builtin("the woman walks forward with the tiny box balanced on her head").unwrap();
    let kinds: Vec<&str> = plan.actions.iter().map(|a| a.kind()).collect();
    assert_eq!(kinds, ["approach", "balance_on_head", "carry"]);
    // In a hand it stays a carry.
    let plan =
        plan_builtin("a person walks to the door with the backpack in the left hand").unwrap();
    let kinds: Vec<&str> = plan.actions.iter().map(|a| a.kind()).collect();
    assert_eq!(kinds, ["approach", "pick_up", "carry"]);
}
