//! Multi-step prompts: every step in time order, with its parameters.

use interdreamer_core::plan::{Action, Axis, Direction, Hands, Side, plan_builtin};

fn script(text: &str) -> Vec<Action> {
    match plan_builtin(text) {
        Ok(p) => p.actions,
        Err(e) => panic!("{text}: {e}"),
    }
}

fn check(text: &str, want: &[Action]) {
    let got = script(text);
    assert_eq!(got, want, "\n{text}\n got: {got:#?}");
}

fn approach() -> Action {
    Action::Approach { duration_s: None }
}
fn pick_up(hands: Hands) -> Action {
    Action::PickUp {
        hands,
        duration_s: None,
    }
}
fn put_down() -> Action {
    Action::PutDown { duration_s: None }
}
fn walk(direction: Direction, distance_m: Option<f32>, steps: Option<u32>) -> Action {
    Action::Walk {
        direction,
        pace: None,
        distance_m,
        steps,
        duration_s: None,
    }
}
fn carry(hands: Hands, direction: Direction, distance_m: Option<f32>) -> Action {
    Action::Carry {
        hands,
        direction,
        distance_m,
        steps: None,
        duration_s: None,
    }
}
fn turn(angle_deg: f32, clockwise: bool) -> Action {
    Action::Turn {
        angle_deg,
        clockwise,
        duration_s: None,
    }
}
fn sit() -> Action {
    Action::SitOn { duration_s: None }
}
fn stand_up() -> Action {
    Action::StandUp { duration_s: None }
}
fn kick(foot: Side) -> Action {
    Action::Kick {
        foot,
        duration_s: None,
    }
}

#[test]
fn pick_carry_put_down() {
    use Direction::*;
    check(
        "A person picks up the small box, carries it to the left and puts it down.",
        &[
            approach(),
            pick_up(Hands::Both),
            carry(Hands::Both, Left, None),
            put_down(),
        ],
    );
}

#[test]
fn after_clause_first_is_kept_first() {
    check(
        "After sitting on the chair for 3 seconds, the man stands up and walks forward two metres.",
        &[
            approach(),
            Action::SitOn {
                duration_s: Some(3.0),
            },
            stand_up(),
            walk(Direction::Forward, Some(2.0), None),
        ],
    );
}

#[test]
fn trailing_after_clause_is_moved_before() {
    check(
        "The woman sits down on the stool after walking three steps to the right.",
        &[walk(Direction::Right, None, Some(3)), approach(), sit()],
    );
}

#[test]
fn leading_before_clause_is_moved_after() {
    check(
        "Before kicking the ball with his left foot, someone takes three steps back.",
        &[
            walk(Direction::Backward, None, Some(3)),
            approach(),
            kick(Side::Left),
        ],
    );
}

#[test]
fn trailing_before_clause_stays_after() {
    check(
        "A person turns 90 degrees to the right before picking up the toolbox with the left hand.",
        &[turn(90.0, true), approach(), pick_up(Hands::Left)],
    );
}

#[test]
fn while_holding_starts_with_the_grasp() {
    check(
        "A person walks clockwise while holding a small box with the left hand.",
        &[
            approach(),
            pick_up(Hands::Left),
            Action::WalkCircle {
                clockwise: true,
                radius_m: None,
                laps: None,
                duration_s: None,
            },
        ],
    );
}

#[test]
fn lift_turn_walk_half_a_metre_put_down() {
    check(
        "A person lifts the box with both hands, turns 90 degrees clockwise, walks half a metre forward and then puts it down.",
        &[
            approach(),
            pick_up(Hands::Both),
            turn(90.0, true),
            walk(Direction::Forward, Some(0.5), None),
            put_down(),
        ],
    );
}

#[test]
fn hand_over_then_walk_in_metres() {
    check(
        "He picks up the toolbox with his right hand, passes it to his left hand, and walks 2 m to the right.",
        &[
            approach(),
            pick_up(Hands::Right),
            Action::HandOver {
                from: Side::Right,
                to: Side::Left,
                duration_s: None,
            },
            walk(Direction::Right, Some(2.0), None),
        ],
    );
}

#[test]
fn steps_in_words_turn_around_sit() {
    check(
        "A person walks forward five steps, turns around, and sits on the stool.",
        &[
            walk(Direction::Forward, None, Some(5)),
            turn(180.0, true),
            approach(),
            sit(),
        ],
    );
}

#[test]
fn push_then_pull_with_distance() {
    check(
        "Someone pushes the table 1.5 metres forward with both hands and then pulls it back.",
        &[
            approach(),
            Action::Push {
                hands: Hands::Both,
                direction: Direction::Forward,
                distance_m: Some(1.5),
                duration_s: None,
            },
            Action::Pull {
                hands: Hands::Both,
                direction: Direction::Backward,
                distance_m: None,
                duration_s: None,
            },
        ],
    );
}

#[test]
fn negated_step_is_left_out() {
    check(
        "The man does not sit on the chair; instead he pushes it to the left with both hands.",
        &[
            approach(),
            Action::Push {
                hands: Hands::Both,
                direction: Direction::Left,
                distance_m: None,
                duration_s: None,
            },
        ],
    );
}

#[test]
fn without_the_left_hand_then_throw() {
    check(
        "A person picks up the box without using the left hand, then throws it forward.",
        &[
            approach(),
            pick_up(Hands::Right),
            Action::Throw {
                hands: Hands::Right,
                direction: Direction::Forward,
                distance_m: None,
                duration_s: None,
            },
        ],
    );
}

#[test]
fn repeats_and_counts() {
    check(
        "A person kicks the ball twice with the right foot and then walks away.",
        &[
            approach(),
            kick(Side::Right),
            kick(Side::Right),
            walk(Direction::Forward, None, None),
        ],
    );
    check(
        "A person walks in a circle twice counterclockwise.",
        &[Action::WalkCircle {
            clockwise: false,
            radius_m: None,
            laps: Some(2.0),
            duration_s: None,
        }],
    );
}

#[test]
fn wear_walk_take_off() {
    check(
        "A person puts on the backpack, walks forward 3 metres and takes it off.",
        &[
            approach(),
            Action::Wear { duration_s: None },
            walk(Direction::Forward, Some(3.0), None),
            Action::TakeOff { duration_s: None },
        ],
    );
}

#[test]
fn overhead_wait_drop() {
    check(
        "The person lifts the yoga mat over his head with both hands, waits for two seconds and drops it.",
        &[
            approach(),
            pick_up(Hands::Both),
            Action::LiftOverhead {
                hands: Hands::Both,
                duration_s: None,
            },
            Action::Idle { duration_s: 2.0 },
            put_down(),
        ],
    );
}

#[test]
fn rotate_anticlockwise_then_put_down() {
    check(
        "She picks up the monitor with both hands, rotates it 45 degrees anticlockwise and puts it down.",
        &[
            approach(),
            pick_up(Hands::Both),
            Action::Rotate {
                angle_deg: 45.0,
                axis: Axis::Vertical,
                clockwise: false,
                duration_s: None,
            },
            put_down(),
        ],
    );
}

#[test]
fn walk_then_kick_with_the_left() {
    check(
        "First the boy walks 4 metres forward, then he turns left and kicks the football with his left.",
        &[
            walk(Direction::Forward, Some(4.0), None),
            turn(90.0, false),
            approach(),
            kick(Side::Left),
        ],
    );
}

#[test]
fn carry_to_the_left_participle() {
    check(
        "A person walks to the left carrying the monitor with both hands.",
        &[
            approach(),
            pick_up(Hands::Both),
            walk(Direction::Left, None, None),
        ],
    );
}

#[test]
fn long_prompt_with_many_steps() {
    check(
        "A man walks two steps forward, picks up the large box with both hands, turns 180 degrees, \
         carries it 3 metres forward, puts it down, and then sits on it for five seconds.",
        &[
            walk(Direction::Forward, None, Some(2)),
            approach(),
            pick_up(Hands::Both),
            turn(180.0, true),
            carry(Hands::Both, Direction::Forward, Some(3.0)),
            put_down(),
            Action::SitOn {
                duration_s: Some(5.0),
            },
        ],
    );
}

#[test]
fn sit_stand_walk_in_feet_and_centimetres() {
    check(
        "Someone sits on the stool, stands up, walks 50 cm to the left and then walks six feet backward.",
        &[
            approach(),
            sit(),
            stand_up(),
            walk(Direction::Left, Some(0.5), None),
            walk(Direction::Backward, Some(6.0 * 0.3048), None),
        ],
    );
}

#[test]
fn first_then_finally() {
    check(
        "A person first turns to the right, then walks forward four metres, and finally sits down on the wooden chair.",
        &[
            turn(90.0, true),
            walk(Direction::Forward, Some(4.0), None),
            approach(),
            sit(),
        ],
    );
}

#[test]
fn stand_on_it_after_approach() {
    check(
        "A person approaches the stool and stands on it.",
        &[approach(), Action::StandOn { duration_s: None }],
    );
}
