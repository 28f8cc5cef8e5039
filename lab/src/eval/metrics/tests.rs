use super::*;

fn at(x: f64) -> Point3<f64> {
    Point3::new(x, 0.0, 0.0)
}

#[test]
fn a_perfect_planner_has_area_one_and_a_useless_one_zero() {
    let perfect = TargetResult {
        proposals: (0..4)
            .map(|i| Evaluated {
                score: 0.9,
                outcome: TrialOutcome::Success,
                position: at(i as f64 * 0.1),
            })
            .collect(),
        ground_truth: (0..4).map(|i| at(i as f64 * 0.1 + 0.005)).collect(),
        shape: "box",
        ..TargetResult::default()
    };
    let c = curve(&[perfect], 10);
    assert!((c[0].success - 1.0).abs() < 1e-12 && (c[0].coverage - 1.0).abs() < 1e-12);
    assert!((auc(&c) - 1.0).abs() < 1e-12);
    let useless = TargetResult {
        proposals: vec![Evaluated {
            score: 0.5,
            outcome: TrialOutcome::Missed,
            position: at(5.0),
        }],
        ground_truth: vec![at(0.0)],
        shape: "mug",
        ..TargetResult::default()
    };
    assert_eq!(auc(&curve(&[useless], 10)), 0.0);
}

#[test]
fn raising_the_threshold_trades_coverage_for_success() {
    let t = TargetResult {
        proposals: vec![
            Evaluated {
                score: 0.95,
                outcome: TrialOutcome::Success,
                position: at(0.0),
            },
            Evaluated {
                score: 0.3,
                outcome: TrialOutcome::Missed,
                position: at(0.1),
            },
            Evaluated {
                score: 0.3,
                outcome: TrialOutcome::Success,
                position: at(0.2),
            },
        ],
        ground_truth: vec![at(0.0), at(0.2)],
        shape: "box",
        ..TargetResult::default()
    };
    let c = curve(std::slice::from_ref(&t), 10);
    assert_eq!(c[0].selected, 3);
    assert!((c[0].success - 2.0 / 3.0).abs() < 1e-12 && (c[0].coverage - 1.0).abs() < 1e-12);
    let high = c.last().unwrap();
    assert_eq!(high.selected, 0);
    let mid = &c[5];
    assert_eq!((mid.selected, mid.success, mid.coverage), (1, 1.0, 0.5));
    let low = outcomes(std::slice::from_ref(&t), 0.2);
    assert_eq!((low.success, low.missed, low.blocked), (2, 1, 0));
    assert_eq!(outcomes(std::slice::from_ref(&t), 0.5).success, 1);
}

#[test]
fn operating_points_are_matched_on_the_other_method_s_coverage_and_success() {
    let point = |threshold, success, coverage, selected| CurvePoint {
        threshold,
        success,
        coverage,
        selected,
    };
    let c = [
        point(0.1, 0.5, 0.4, 100),
        point(0.5, 0.7, 0.3, 60),
        point(0.7, 0.9, 0.1, 20),
        point(0.9, 0.0, 0.0, 0),
    ];
    assert_eq!(best_success_covering(&c, 0.25), Some(c[1]));
    assert_eq!(best_success_covering(&c, 0.05), Some(c[2]));
    assert_eq!(best_success_covering(&c, 0.5), None);
    assert_eq!(best_coverage_succeeding(&c, 0.6), Some(c[1]));
    assert_eq!(best_coverage_succeeding(&c, 0.3), Some(c[0]));
    // A threshold that selects nothing is no operating point, whatever its numbers.
    assert_eq!(best_coverage_succeeding(&c, 0.95), None);
    assert_eq!(best_success_covering(&c, 0.0), Some(c[2]));
}

#[test]
fn the_first_pick_is_the_chosen_grasp_and_a_target_without_one_fails() {
    let t = |choice, held_out| TargetResult {
        proposals: vec![
            Evaluated {
                score: 0.4,
                outcome: TrialOutcome::Success,
                position: at(0.0),
            },
            Evaluated {
                score: 0.8,
                outcome: TrialOutcome::Dropped,
                position: at(0.1),
            },
        ],
        ground_truth: vec![],
        shape: "mug",
        held_out,
        choice,
    };
    // The executive chose the 0.4 grasp (the 0.8 one's motion ran into the clutter).
    let picked = t(Choice::Tried(TrialOutcome::Success), false);
    let blocked = t(Choice::Tried(TrialOutcome::Blocked), true);
    let none = t(Choice::Colliding, true);
    assert_eq!(first_pick(std::slice::from_ref(&picked)), 1.0);
    let all = [picked.clone(), blocked, none];
    assert!((first_pick(&all) - 1.0 / 3.0).abs() < 1e-12);
    assert!((choice_share(&all, TrialOutcome::Blocked) - 1.0 / 3.0).abs() < 1e-12);
    let ended = choice_shares(&all);
    assert!((ended.success - 1.0 / 3.0).abs() < 1e-12, "{ended:?}");
    assert!((ended.blocked - 1.0 / 3.0).abs() < 1e-12, "{ended:?}");
    assert_eq!(
        (ended.colliding, ended.missed, ended.dropped),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(first_pick(&[]), 0.0);
    let why = unchosen(&all);
    assert!((why.colliding - 1.0 / 3.0).abs() < 1e-12, "{why:?}");
    assert_eq!((why.no_grasp, why.unreachable), (0.0, 0.0));
    let split = by_split(&all);
    assert_eq!(
        split.iter().map(|g| (g.0, g.1.len())).collect::<Vec<_>>(),
        vec![("in-family", 1), ("held-out", 2)]
    );
    // The one success scores below the one failure: the ranking is exactly wrong.
    assert_eq!(ranking_auroc(std::slice::from_ref(&picked)), Some(0.0));
}

#[test]
fn the_ranking_auroc_counts_ordered_pairs_and_ties_half() {
    let proposal = |score, outcome| Evaluated {
        score,
        outcome,
        position: at(0.0),
    };
    let t = |shape, proposals| TargetResult {
        proposals,
        ground_truth: vec![],
        shape,
        ..TargetResult::default()
    };
    let box_target = t(
        "box",
        vec![
            proposal(0.95, TrialOutcome::Success),
            proposal(0.3, TrialOutcome::Missed),
            proposal(0.3, TrialOutcome::Success),
        ],
    );
    // (0.95 over 0.3) counts 1, the tie at 0.3 counts half: 1.5 of 2 pairs.
    assert_eq!(ranking_auroc(std::slice::from_ref(&box_target)), Some(0.75));
    let mug_target = t(
        "mug",
        vec![
            proposal(0.9, TrialOutcome::Dropped),
            proposal(0.1, TrialOutcome::Colliding),
        ],
    );
    assert_eq!(ranking_auroc(std::slice::from_ref(&mug_target)), None);
    // Pooled: successes {0.95, 0.3} against failures {0.9, 0.3, 0.1}: 1+1+1 + 0+0.5+1.
    let pooled = ranking_auroc(&[box_target.clone(), mug_target.clone()]).unwrap();
    assert!((pooled - 4.5 / 6.0).abs() < 1e-12, "{pooled}");
    let all = [box_target.clone(), mug_target, box_target];
    let groups = by_shape(&all);
    assert_eq!(
        groups.iter().map(|g| (g.0, g.1.len())).collect::<Vec<_>>(),
        vec![("box", 2), ("mug", 1)]
    );
}
