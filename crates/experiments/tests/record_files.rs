//! Known answers for the files a run writes: `trials.csv`, `summary.csv` and `evaluation.csv`
//! pinned to literal text, and the checksum of older manifests (FNV-1a) pinned to the published
//! test vectors, so that neither can drift while the code still agrees with itself.

use deictic_blocks::DifficultyClass;
use deictic_experiments::checksum::Fnv1a;
use deictic_experiments::output::{evaluation_csv, summary_csv, trials_csv};
use deictic_experiments::records::{EvaluationRecord, SummaryRow, TrialRecord};

/// The three record files pinned to literal text, written out here rather than built from
/// `TRIAL_HEADER`, `fields()` or the serde names: each row gives every field a value of its
/// own, so two columns swapped in a header, in a record's field order or in a writer fail
/// here, where the comparisons with the csv crate (`output.rs`'s tests) would still agree.
#[test]
fn the_record_files_are_the_documented_text() {
    let trial = TrialRecord {
        run: 3,
        trial: 7,
        class: DifficultyClass::Difficult,
        steps: 11,
        solved: true,
        optimal_steps: 9,
        perceptual_actions: 44,
        updates: [101, 102, 103, 104],
        overestimates: [201, 202, 203, 204],
        suppressions: [301, 302, 303, 304],
        labelled: [401, 402, 403, 404],
        inconsistent: [501, 502, 503, 4_000_000_000],
    };
    assert_eq!(
        String::from_utf8(trials_csv(&[trial])).unwrap(),
        "run,trial,class,steps,solved,optimal_steps,perceptual_actions,\
         updates_easy,updates_intermediate,updates_difficult,updates_most_difficult,\
         overestimates_easy,overestimates_intermediate,overestimates_difficult,\
         overestimates_most_difficult,\
         suppressions_easy,suppressions_intermediate,suppressions_difficult,\
         suppressions_most_difficult,\
         labelled_easy,labelled_intermediate,labelled_difficult,labelled_most_difficult,\
         inconsistent_easy,inconsistent_intermediate,inconsistent_difficult,\
         inconsistent_most_difficult\n\
         3,7,2,11,1,9,44,101,102,103,104,201,202,203,204,301,302,303,304,\
         401,402,403,404,501,502,503,4000000000\n"
    );
    let summary = SummaryRow {
        trial: 4,
        group: "easy".to_string(),
        n: 49,
        steps_mean: 22.5,
        steps_ci95: 2.25,
        success_mean: 0.375,
        success_ci95: 0.125,
        optimal_mean: 1.5,
        perceptual_mean: 93.75,
        updates: 1430,
        overestimation: 0.0,
        suppression: 0.25,
        inconsistency: 0.6483457844183564,
    };
    assert_eq!(
        String::from_utf8(summary_csv(&[summary])).unwrap(),
        "trial,group,n,steps_mean,steps_ci95,success_mean,success_ci95,optimal_mean,\
         perceptual_mean,updates,overestimation,suppression,inconsistency\n\
         4,easy,49,22.5,2.25,0.375,0.125,1.5,93.75,1430,0.0,0.25,0.6483457844183564\n"
    );
    let evaluation = EvaluationRecord {
        run: 2,
        after: 50,
        trial: 3,
        class: DifficultyClass::Intermediate,
        steps: 12,
        solved: false,
        optimal_steps: 7,
        perceptual_actions: 48,
    };
    assert_eq!(
        String::from_utf8(evaluation_csv(&[evaluation])).unwrap(),
        "run,after,trial,class,steps,solved,optimal_steps,perceptual_actions\n\
         2,50,3,1,12,0,7,48\n"
    );
}

/// FNV-1a 64 (the checksum of manifests written before XXH64) against the published test
/// vectors of Fowler, Noll and Vo: the empty input is the offset basis.
#[test]
fn fnv1a_is_the_published_64_bit_hash() {
    for (input, want) in [
        (&b""[..], "cbf29ce484222325"),
        (b"a", "af63dc4c8601ec8c"),
        (b"foobar", "85944171f73967e8"),
    ] {
        let mut h = Fnv1a::new();
        h.update(input);
        assert_eq!(h.hex(), want, "{:?}", std::str::from_utf8(input));
    }
}
