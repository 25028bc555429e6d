//! The tidy per-trial records (one row per run and trial) and their summaries across runs (mean and
//! 95 % CI per trial, overall and by difficulty class). These rows are what the CSV files hold,
//! what the figures are drawn from, and what the claims of the report are checked against.

use deictic_blocks::DifficultyClass;
use deictic_learners::TrialReport;
use serde::{Deserialize, Serialize};

/// Names of the four difficulty classes, easiest first, as used in column names and figures
/// ([`DifficultyClass::name`] of [`DifficultyClass::ALL`]).
pub const CLASS_NAMES: [&str; 4] = [
    DifficultyClass::ALL[0].name(),
    DifficultyClass::ALL[1].name(),
    DifficultyClass::ALL[2].name(),
    DifficultyClass::ALL[3].name(),
];

/// One trial of one run (a row of `trials.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Run index (0-based).
    pub run: u32,
    /// Trial index within the run (0-based).
    pub trial: u32,
    /// Difficulty class of the instance (blocks above green at the start), written as its index
    /// 0 (easy) … 3 (most difficult).
    #[serde(with = "class_index")]
    pub class: DifficultyClass,
    /// Overt actions taken.
    pub steps: u32,
    /// Whether the goal was reached within n_quit.
    pub solved: bool,
    /// Optimal overt steps of the instance (from `optimal_plan`).
    pub optimal_steps: u32,
    /// Perceptual actions taken.
    pub perceptual_actions: u32,
    /// Overt-decision updates whose world state was of each class (easy … most difficult).
    pub updates: [u32; 4],
    /// Updates with a negative error (overestimations), by class of the world state.
    pub overestimates: [u32; 4],
    /// Suppressed updates, by class of the world state.
    pub suppressions: [u32; 4],
    /// Updates whose decision the exact consistency analysis could label, by class of the world
    /// state (0 when the task is too large for the analysis).
    pub labelled: [u32; 4],
    /// Labelled updates whose decision (the lion) is inconsistent, by class of the world state.
    pub inconsistent: [u32; 4],
}

/// One greedy evaluation trial (a row of `evaluation.csv`): the learner followed its policy
/// (p = p' = 1) and learned nothing, on a pile from the run's evaluation generator
/// (`crate::runner::evaluation_rng`), after `after` learning trials of run `run`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvaluationRecord {
    /// Run index (0-based).
    pub run: u32,
    /// Learning trials of the run before this evaluation (a multiple of `evaluation.every`).
    pub after: u32,
    /// Index of this trial within its evaluation (0-based).
    pub trial: u32,
    /// Difficulty class of the pile, as its index 0 (easy) … 3 (most difficult).
    #[serde(with = "class_index")]
    pub class: DifficultyClass,
    /// Overt actions taken.
    pub steps: u32,
    /// Whether the goal was reached within n_quit.
    pub solved: bool,
    /// Optimal overt steps of the pile (as in `trials.csv`).
    pub optimal_steps: u32,
    /// Perceptual actions taken.
    pub perceptual_actions: u32,
}

/// The header of `evaluation.csv`, in [`EvaluationRecord`]'s field order.
pub const EVALUATION_HEADER: [&str; 8] = [
    "run",
    "after",
    "trial",
    "class",
    "steps",
    "solved",
    "optimal_steps",
    "perceptual_actions",
];

/// The `class` column's value as a class (an index 0..=3).
fn class_column(index: u32) -> Result<DifficultyClass, String> {
    DifficultyClass::from_index(index as usize)
        .ok_or_else(|| format!("column class: {index} is not 0..=3"))
}

/// The `solved` column's value (`0` or `1`).
fn solved_column(field: &str) -> Result<bool, String> {
    match field {
        "0" => Ok(false),
        "1" => Ok(true),
        other => Err(format!("column solved: {other:?} is not 0 or 1")),
    }
}

/// Appends the decimal digits of `n` to `out`.
#[inline]
pub(crate) fn push_decimal(out: &mut Vec<u8>, mut n: u32) {
    if n < 10 {
        // Most fields of a trial row are one digit (counts of a class's updates, 0 or 1).
        out.push(b'0' + n as u8);
        return;
    }
    let mut digits = [0u8; 10];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[i..]);
}

/// Appends `v` to `out` exactly as `format!("{v}")` writes it (Rust's `Display` for `f64`: the
/// shortest digits that read back as `v`, in positional notation, `-0` for −0, no `.0` after an
/// integer), without the formatting machinery. The digits come from `ryu`, which finds the same
/// shortest digits closest to `v`, except at an exact tie between two of them (`v` halfway
/// between), where `ryu` takes the even one and `Display` the larger in magnitude; that case is
/// detected exactly and rounded as `Display` does. Tested against `Display` on every power of ten
/// and its neighbours and on hundreds of thousands of random values (below); the reproduction's
/// `chain.csv` files are byte-identical to those written with `Display`.
#[inline]
pub(crate) fn push_f64_display(out: &mut Vec<u8>, v: f64) {
    let mut buffer = ryu::Buffer::new();
    if v.is_finite() && !may_be_halfway(v) {
        let text = buffer.format_finite(v).as_bytes();
        if !text.contains(&b'e') {
            // `ddd.0` for an integer, else already as Display writes it (`dd.ddd`, `0.000ddd`).
            out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
            return;
        }
    }
    push_f64_display_rewritten(out, v, &mut buffer);
}

/// Whether `v` could be exactly halfway between two shortest decimals, which needs its exact
/// decimal expansion to be short (at most 18 significant digits) and its spacing to be at least
/// a unit of the last digit: false for all but integers from 2^53 and values with few significant
/// bits, so that the exact test of [`halfway_above`] is rarely reached.
#[inline]
fn may_be_halfway(v: f64) -> bool {
    let bits = v.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    if exponent == 0 {
        // Zero and the subnormals, whose expansions are hundreds of digits long.
        return false;
    }
    let mantissa = fraction | 1 << 52;
    // v = odd × 2^e.
    let e = exponent - 1075 + mantissa.trailing_zeros() as i32;
    let odd = mantissa >> mantissa.trailing_zeros();
    if e >= 0 {
        // An integer: below 2^53 its own digits are the shortest.
        exponent - 1023 >= 53
    } else {
        // odd × 5^−e significant digits.
        e >= -25
            && 5u128
                .pow(e.unsigned_abs())
                .checked_mul(u128::from(odd))
                .is_some_and(|m| m < 1_000_000_000_000_000_000)
    }
}

/// [`push_f64_display`] for what `ryu` writes otherwise than `Display`: a value that may be
/// halfway between two shortest decimals, the exponent notation of `ryu`, and the non-finite
/// values.
#[cold]
fn push_f64_display_rewritten(out: &mut Vec<u8>, v: f64, buffer: &mut ryu::Buffer) {
    if !v.is_finite() {
        out.extend_from_slice(v.to_string().as_bytes());
        return;
    }
    let text = buffer.format_finite(v).as_bytes();
    // Read ryu's text (`ddd.0`, `dd.ddd`, `0.000ddd` or `d[.ddd]e±x`) as the digits d1…dn, without
    // leading or trailing zeros, and the point: `v` = ±0.d1…dn × 10^point.
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let (mantissa, exponent) = match text.iter().position(|&b| b == b'e') {
        Some(e) => (
            &text[..e],
            std::str::from_utf8(&text[e + 1..])
                .ok()
                .and_then(|x| x.parse::<i32>().ok())
                .expect("ryu writes a decimal exponent"),
        ),
        None => (text, 0),
    };
    let mut digits = [0u8; 24];
    let mut n = 0;
    let mut point = exponent;
    let mut seen_point = false;
    for &b in mantissa {
        match b {
            b'.' => seen_point = true,
            b'0' if n == 0 => point -= seen_point as i32,
            d => {
                digits[n] = d;
                n += 1;
                point += !seen_point as i32;
            }
        }
    }
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    if n == 0 {
        // ±0.
        out.extend_from_slice(if negative { b"-0" } else { b"0" });
        return;
    }
    let digits = &mut digits[..n];
    if halfway_above(digits, point, v.abs()) {
        // The last digit is even, so one more does not carry.
        digits[n - 1] += 1;
    }
    if negative {
        out.push(b'-');
    }
    if point <= 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', point.unsigned_abs() as usize));
        out.extend_from_slice(digits);
    } else if point as usize >= n {
        out.extend_from_slice(digits);
        out.extend(std::iter::repeat_n(b'0', point as usize - n));
    } else {
        let (whole, fraction) = digits.split_at(point as usize);
        out.extend_from_slice(whole);
        out.push(b'.');
        out.extend_from_slice(fraction);
    }
}

/// Whether `magnitude` is exactly halfway between the decimal 0.d1…dn × 10^point (`digits`, the
/// last one even) and the next one up: the tie that `ryu` rounds to the even digit and `Display`
/// up. The midpoint M × 10^q (M = d1…dn5) equals a double only if it is K × 2^e with K odd below
/// 2^53, which integer arithmetic decides exactly.
fn halfway_above(digits: &[u8], point: i32, magnitude: f64) -> bool {
    let Some(&last) = digits.last() else {
        return false;
    };
    if !(last - b'0').is_multiple_of(2) || digits.len() > 17 {
        return false;
    }
    let m = digits
        .iter()
        .fold(0u64, |m, &d| m * 10 + u64::from(d - b'0'))
        * 10
        + 5;
    let q = point - digits.len() as i32 - 1;
    let (twos, odd) = (m.trailing_zeros() as i32, m >> m.trailing_zeros());
    // M × 10^q = odd × 5^q × 2^(twos + q).
    let k = if q >= 0 {
        match 5u128
            .checked_pow(q as u32)
            .and_then(|p| p.checked_mul(u128::from(odd)))
        {
            Some(k) => k,
            None => return false,
        }
    } else {
        match 5u64.checked_pow(q.unsigned_abs()) {
            Some(p) if odd.is_multiple_of(p) => u128::from(odd / p),
            _ => return false,
        }
    };
    let e = twos + q;
    if k >= 1 << 53 || !(-1022..=1023).contains(&e) {
        return false;
    }
    let scale = f64::from_bits(((e + 1023) as u64) << 52);
    (k as f64) * scale == magnitude
}

/// Appends `numbers` as one CSV row (joined by commas, then a newline) to `out`.
fn push_csv_row(out: &mut Vec<u8>, numbers: impl IntoIterator<Item = u32>) {
    for (i, n) in numbers.into_iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        push_decimal(out, n);
    }
    out.push(b'\n');
}

/// The count parser of one CSV row under `header`: `count(i)` parses field `i`, naming its
/// column when it is not a count; an error first if the row has the wrong number of fields.
fn count_fields<'a>(
    fields: &'a [&'a str],
    header: &'a [&'a str],
) -> Result<impl Fn(usize) -> Result<u32, String> + 'a, String> {
    if fields.len() != header.len() {
        return Err(format!(
            "expected {} fields, found {}",
            header.len(),
            fields.len()
        ));
    }
    Ok(move |i: usize| {
        fields[i]
            .parse::<u32>()
            .map_err(|_| format!("column {}: not a count: {:?}", header[i], fields[i]))
    })
}

/// The header of `trials.csv`.
pub const TRIAL_HEADER: [&str; 27] = [
    "run",
    "trial",
    "class",
    "steps",
    "solved",
    "optimal_steps",
    "perceptual_actions",
    "updates_easy",
    "updates_intermediate",
    "updates_difficult",
    "updates_most_difficult",
    "overestimates_easy",
    "overestimates_intermediate",
    "overestimates_difficult",
    "overestimates_most_difficult",
    "suppressions_easy",
    "suppressions_intermediate",
    "suppressions_difficult",
    "suppressions_most_difficult",
    "labelled_easy",
    "labelled_intermediate",
    "labelled_difficult",
    "labelled_most_difficult",
    "inconsistent_easy",
    "inconsistent_intermediate",
    "inconsistent_difficult",
    "inconsistent_most_difficult",
];

/// A difficulty class (de)serialized as its index, as in `trials.csv`.
mod class_index {
    use deictic_blocks::DifficultyClass;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(class: &DifficultyClass, s: S) -> Result<S::Ok, S::Error> {
        (class.index() as u8).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DifficultyClass, D::Error> {
        let index = u8::deserialize(d)?;
        DifficultyClass::from_index(index.into())
            .ok_or_else(|| serde::de::Error::custom(format!("class {index} is not 0..=3")))
    }
}

impl TrialRecord {
    /// The record of learning trial `trial` of run `run` on a start pile of class `class` with
    /// `optimal_steps` optimal overt steps, from the learner's `report` of it (steps, solved,
    /// perceptual actions), with every per-class update count zero: the runner counts the
    /// report's updates in by class (`crate::runner`); a learner without lions or consistency
    /// labels may leave them so.
    pub fn of_trial(
        run: u32,
        trial: u32,
        class: DifficultyClass,
        optimal_steps: u32,
        report: &TrialReport,
    ) -> Self {
        Self {
            run,
            trial,
            class,
            steps: report.steps,
            solved: report.solved,
            optimal_steps,
            perceptual_actions: report.perceptual_actions,
            updates: [0; 4],
            overestimates: [0; 4],
            suppressions: [0; 4],
            labelled: [0; 4],
            inconsistent: [0; 4],
        }
    }

    /// The CSV fields in [`TRIAL_HEADER`] order.
    pub fn fields(&self) -> Vec<String> {
        let mut f = vec![
            self.run.to_string(),
            self.trial.to_string(),
            self.class.index().to_string(),
            self.steps.to_string(),
            (self.solved as u8).to_string(),
            self.optimal_steps.to_string(),
            self.perceptual_actions.to_string(),
        ];
        for arr in [
            &self.updates,
            &self.overestimates,
            &self.suppressions,
            &self.labelled,
            &self.inconsistent,
        ] {
            f.extend(arr.iter().map(u32::to_string));
        }
        f
    }

    /// Appends the record as one CSV row (the [`TrialRecord::fields`] joined by commas, then a
    /// newline) to `out`, without allocating a string per field: `trials.csv` of a full
    /// reproduction has over a million rows.
    pub fn write_csv_row(&self, out: &mut Vec<u8>) {
        let head = [
            self.run,
            self.trial,
            self.class.index() as u32,
            self.steps,
            self.solved as u32,
            self.optimal_steps,
            self.perceptual_actions,
        ];
        let counts = [
            &self.updates,
            &self.overestimates,
            &self.suppressions,
            &self.labelled,
            &self.inconsistent,
        ];
        push_csv_row(
            out,
            head.into_iter()
                .chain(counts.into_iter().flatten().copied()),
        );
    }

    /// Parses one CSV row in [`TRIAL_HEADER`] order.
    pub fn from_fields(fields: &[&str]) -> Result<Self, String> {
        let num = count_fields(fields, &TRIAL_HEADER)?;
        let mut numbers = [0u32; TRIAL_HEADER.len()];
        for (i, n) in numbers.iter_mut().enumerate() {
            if i != 4 {
                *n = num(i)?;
            }
        }
        numbers[4] = solved_column(fields[4])? as u32;
        Self::from_numbers(numbers)
    }

    /// The record of a row's numbers in [`TRIAL_HEADER`] order (`solved` as 0 or 1): what
    /// [`TrialRecord::from_fields`] gives once each field is parsed; an error naming the column
    /// for a class outside 0..=3 or a `solved` other than 0 or 1.
    pub fn from_numbers(numbers: [u32; TRIAL_HEADER.len()]) -> Result<Self, String> {
        let arr = |start: usize| -> [u32; 4] {
            [
                numbers[start],
                numbers[start + 1],
                numbers[start + 2],
                numbers[start + 3],
            ]
        };
        let solved = match numbers[4] {
            0 => false,
            1 => true,
            other => return Err(format!("column solved: \"{other}\" is not 0 or 1")),
        };
        Ok(Self {
            run: numbers[0],
            trial: numbers[1],
            class: class_column(numbers[2])?,
            steps: numbers[3],
            solved,
            optimal_steps: numbers[5],
            perceptual_actions: numbers[6],
            updates: arr(7),
            overestimates: arr(11),
            suppressions: arr(15),
            labelled: arr(19),
            inconsistent: arr(23),
        })
    }
}

impl EvaluationRecord {
    /// The record's numbers in [`EVALUATION_HEADER`] order (`solved` as 0 or 1).
    fn numbers(&self) -> [u32; 8] {
        [
            self.run,
            self.after,
            self.trial,
            self.class.index() as u32,
            self.steps,
            self.solved as u32,
            self.optimal_steps,
            self.perceptual_actions,
        ]
    }

    /// Appends the record as one CSV row (its numbers in [`EVALUATION_HEADER`] order joined by
    /// commas, then a newline) to `out`.
    pub fn write_csv_row(&self, out: &mut Vec<u8>) {
        push_csv_row(out, self.numbers());
    }

    /// Parses one CSV row in [`EVALUATION_HEADER`] order.
    pub fn from_fields(fields: &[&str]) -> Result<Self, String> {
        let num = count_fields(fields, &EVALUATION_HEADER)?;
        let class = class_column(num(3)?)?;
        let solved = solved_column(fields[5])?;
        Ok(Self {
            run: num(0)?,
            after: num(1)?,
            trial: num(2)?,
            class,
            steps: num(4)?,
            solved,
            optimal_steps: num(6)?,
            perceptual_actions: num(7)?,
        })
    }
}

/// Mean and half-width of the 95 % confidence interval (normal approximation, 1.96·sd/√n).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Estimate {
    /// Sample mean (NaN-free: 0 when there are no samples).
    pub mean: f64,
    /// Half-width of the 95 % CI (0 with fewer than two samples).
    pub ci95: f64,
    /// Number of samples.
    pub n: u32,
}

impl Estimate {
    /// The estimate of a sample.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let (mut n, mut sum, mut sum_sq) = (0u32, 0.0, 0.0);
        for v in values {
            n += 1;
            sum += v;
            sum_sq += v * v;
        }
        Self::from_sums(n, sum, sum_sq)
    }

    /// The estimate of a sample of `n` values with sum `sum` and sum of squares `sum_sq`: that of
    /// [`Estimate::of`] (the same arithmetic), for a reader that keeps sums instead of values.
    ///
    /// The one-pass variance (sum of squares less n·mean²) loses the digits the values share: for
    /// values whose spread is below about 1e-8 of their size (1e9 ± 1, say) the CI comes out 0.
    /// The report's values (rates, steps, ratios near 1, chain values of at most the goal
    /// reward with spreads far above that) are not near it; [`Estimate::of`] keeps the same
    /// arithmetic so that an estimate from sums and one from values are equal to the bit.
    pub fn from_sums(n: u32, sum: f64, sum_sq: f64) -> Self {
        if n == 0 {
            return Self::default();
        }
        let mean = sum / n as f64;
        let ci95 = if n > 1 {
            let var = ((sum_sq - n as f64 * mean * mean) / (n as f64 - 1.0)).max(0.0);
            1.96 * (var / n as f64).sqrt()
        } else {
            0.0
        };
        Self { mean, ci95, n }
    }

    /// Lower end of the CI.
    pub fn low(&self) -> f64 {
        self.mean - self.ci95
    }

    /// Upper end of the CI.
    pub fn high(&self) -> f64 {
        self.mean + self.ci95
    }
}

/// One row of `summary.csv`: one trial index, one group (all instances, or one class).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// Trial index (0-based).
    pub trial: u32,
    /// `all`, or a class name of [`CLASS_NAMES`] (instances of that class at the start).
    pub group: String,
    /// Runs whose instance at this trial is in the group.
    pub n: u32,
    /// Mean overt steps.
    pub steps_mean: f64,
    /// 95 % CI half-width of the steps.
    pub steps_ci95: f64,
    /// Fraction solved.
    pub success_mean: f64,
    /// 95 % CI half-width of the fraction solved.
    pub success_ci95: f64,
    /// Mean optimal steps of the instances.
    pub optimal_mean: f64,
    /// Mean perceptual actions.
    pub perceptual_mean: f64,
    /// Updates of world states of this class (for `all`: of every class), summed over runs.
    pub updates: u64,
    /// Fraction of those updates that overestimated (negative error); NaN-free: 0 when no updates.
    pub overestimation: f64,
    /// Fraction of those updates that were suppressed.
    pub suppression: f64,
    /// Fraction of the labelled updates whose lion was truly inconsistent (exact analysis); 0 when
    /// none were labelled.
    pub inconsistency: f64,
}

/// The overt updates of one summary group at one trial, summed over runs: what the fractions of a
/// [`SummaryRow`] divide.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UpdateCounts {
    /// Updates of world states of the group.
    pub updates: u64,
    /// Those with a negative error.
    pub overestimates: u64,
    /// Those suppressed.
    pub suppressions: u64,
    /// Those labelled by the exact analysis.
    pub labelled: u64,
    /// Labelled ones whose decision is inconsistent.
    pub inconsistent: u64,
}

impl SummaryRow {
    /// The row of `group` (0 = `all`, then the classes easiest first) at `trial`, from the
    /// estimates over the group's trials and its update counts; the one place the row's
    /// fractions are computed (0 when there is nothing to divide by).
    pub fn from_parts(
        trial: u32,
        group: usize,
        steps: Estimate,
        success: Estimate,
        optimal_mean: f64,
        perceptual_mean: f64,
        counts: UpdateCounts,
    ) -> Self {
        let frac = |k: u64, of: u64| if of == 0 { 0.0 } else { k as f64 / of as f64 };
        SummaryRow {
            trial,
            group: if group == 0 {
                "all".to_string()
            } else {
                CLASS_NAMES[group - 1].to_string()
            },
            n: steps.n,
            steps_mean: steps.mean,
            steps_ci95: steps.ci95,
            success_mean: success.mean,
            success_ci95: success.ci95,
            optimal_mean,
            perceptual_mean,
            updates: counts.updates,
            overestimation: frac(counts.overestimates, counts.updates),
            suppression: frac(counts.suppressions, counts.updates),
            inconsistency: frac(counts.inconsistent, counts.labelled),
        }
    }
}

/// Summarizes records (any order) into rows sorted by trial, then group (`all` first, then the
/// classes easiest first). `n_trials` is the number of trials per run; records of a later trial
/// are left out. The rows are those of [`SummarySums`] fed with the records.
pub fn summarize(records: &[TrialRecord], n_trials: u32) -> Vec<SummaryRow> {
    let mut sums = SummarySums::new(n_trials);
    sums.add(records);
    sums.rows()
}

/// What `summary.csv` reads from the records, as sums per trial index: per difficulty class at
/// the start, the number of instances and the sums of their steps, squared steps, successes,
/// optimal steps and perceptual actions; and the update counts by class of the world state
/// updated. Every field is a whole number, so the sums are exact whatever order the records are
/// added in (the runner adds each run as it finishes, and holds no record), and the rows are
/// bit for bit those of the same estimates over the values ([`Estimate::from_sums`] is the
/// arithmetic of [`Estimate::of`], whose own sums of whole numbers below 2⁵³ are exact in `f64`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SummarySums {
    /// Per trial index, per class at the start: [n, steps, steps², solved, optimal steps,
    /// perceptual actions].
    members: Vec<[[u64; 6]; 4]>,
    /// Per trial index, per kind (updates, overestimates, suppressions, labelled, inconsistent),
    /// per class of the world state updated: the counts summed over records.
    counts: Vec<[[u64; 4]; 5]>,
}

impl SummarySums {
    /// No records yet, for runs of `n_trials` trials.
    pub fn new(n_trials: u32) -> Self {
        Self {
            members: vec![[[0; 6]; 4]; n_trials as usize],
            counts: vec![[[0; 4]; 5]; n_trials as usize],
        }
    }

    /// Adds `records` (any order; a record of trial `n_trials` or later is left out).
    pub fn add(&mut self, records: &[TrialRecord]) {
        for r in records {
            let t = r.trial as usize;
            let (Some(m), Some(k)) = (self.members.get_mut(t), self.counts.get_mut(t)) else {
                continue;
            };
            let (steps, solved) = (r.steps as u64, r.solved as u64);
            let m = &mut m[r.class.index()];
            m[0] += 1;
            m[1] += steps;
            m[2] += steps * steps;
            m[3] += solved;
            m[4] += r.optimal_steps as u64;
            m[5] += r.perceptual_actions as u64;
            let kinds = [
                &r.updates,
                &r.overestimates,
                &r.suppressions,
                &r.labelled,
                &r.inconsistent,
            ];
            for (sums, counts) in k.iter_mut().zip(kinds) {
                for (sum, &n) in sums.iter_mut().zip(counts) {
                    *sum += n as u64;
                }
            }
        }
    }

    /// The summary rows, sorted by trial, then group (`all` first, then the classes easiest
    /// first).
    pub fn rows(&self) -> Vec<SummaryRow> {
        let mut rows = Vec::with_capacity(self.members.len() * 5);
        for (trial, (members, counts)) in self.members.iter().zip(&self.counts).enumerate() {
            for group in 0..5usize {
                let in_group = |c: usize| group == 0 || c == group - 1;
                let mut m = [0u64; 6];
                let mut k = [0u64; 5];
                for c in (0..4).filter(|&c| in_group(c)) {
                    for (sum, v) in m.iter_mut().zip(members[c]) {
                        *sum += v;
                    }
                    for (sum, kind) in k.iter_mut().zip(counts) {
                        *sum += kind[c];
                    }
                }
                let n = m[0] as u32;
                let mean = |sum: u64| Estimate::from_sums(n, sum as f64, 0.0).mean;
                let steps = Estimate::from_sums(n, m[1] as f64, m[2] as f64);
                // A success is 0 or 1, so its square is itself.
                let success = Estimate::from_sums(n, m[3] as f64, m[3] as f64);
                let counts = UpdateCounts {
                    updates: k[0],
                    overestimates: k[1],
                    suppressions: k[2],
                    labelled: k[3],
                    inconsistent: k[4],
                };
                rows.push(SummaryRow::from_parts(
                    trial as u32,
                    group,
                    steps,
                    success,
                    mean(m[4]),
                    mean(m[5]),
                    counts,
                ));
            }
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `push_f64_display(v)` against `format!("{v}")`.
    fn assert_display(v: f64) {
        let mut out = Vec::new();
        push_f64_display(&mut out, v);
        assert_eq!(
            String::from_utf8(out).unwrap(),
            format!("{v}"),
            "bits {:#x}",
            v.to_bits()
        );
    }

    #[test]
    fn f64_fields_are_written_as_display_writes_them() {
        use rand::{Rng, SeedableRng};
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            0.1 + 0.2,
            1e-5,
            1e-6,
            1.5e-7,
            123e-9,
            1e15,
            1e16,
            1.5e16,
            1e17,
            4e21,
            1e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            2.225e-308,
            f64::EPSILON,
            9007199254740993.0,
            // Exactly halfway between two shortest candidates (…776.2 and …776.3).
            f64::from_bits(0xc31f542a19aaa2a1),
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for v in special {
            assert_display(v);
            assert_display(-v);
        }
        // Every power of ten and its neighbours, where the notation changes.
        for k in -324..=308 {
            let p: f64 = format!("1e{k}").parse().unwrap();
            for v in [
                p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits().saturating_sub(1)),
            ] {
                assert_display(v);
            }
        }
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(20261224);
        for _ in 0..200_000 {
            // Any bit pattern (every magnitude, subnormals, the odd NaN).
            assert_display(f64::from_bits(rng.random()));
            // Values like a chain's: rewards discounted and averaged.
            let v = rng.random_range(0.0..2000.0) * 0.8f64.powi(rng.random_range(0..40));
            assert_display(v);
            assert_display((v * 100.0).round() / 100.0);
            // Integers, which Display writes without `.0`.
            assert_display(rng.random_range(-1e17..1e17f64).trunc());
            // Odd quarters from 2^50 to 2^51 (…776.25: halfway between …776.2 and …776.3, both
            // shortest) and integers from 2^53 to 2^60, where ties are common.
            assert_display((rng.random_range(1u64 << 52..1 << 53) | 1) as f64 / 4.0);
            assert_display(rng.random_range(1u64 << 53..1 << 60) as f64);
        }
    }

    fn rec(run: u32, trial: u32, class: u8, steps: u32, solved: bool) -> TrialRecord {
        TrialRecord {
            run,
            trial,
            class: DifficultyClass::from_index(class.into()).unwrap(),
            steps,
            solved,
            optimal_steps: 2,
            perceptual_actions: 4 * steps,
            updates: [steps, 0, 0, 0],
            overestimates: [1, 0, 0, 0],
            suppressions: [1, 0, 0, 0],
            labelled: [steps, 0, 0, 0],
            inconsistent: [2, 0, 0, 0],
        }
    }

    #[test]
    fn estimate_known_answer() {
        let e = Estimate::of([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(e.mean, 2.5);
        // sd = sqrt(5/3) = 1.29099; ci = 1.96·1.29099/2 = 1.26517
        assert!((e.ci95 - 1.265_170).abs() < 1e-5, "{e:?}");
        assert_eq!(Estimate::of([]), Estimate::default());
    }

    #[test]
    fn summary_groups_by_class_and_counts_overestimation_by_state_class() {
        let records = vec![rec(0, 0, 0, 2, true), rec(1, 0, 1, 30, false)];
        let rows = summarize(&records, 1);
        assert_eq!(rows.len(), 5);
        assert_eq!(rows[0].group, "all");
        assert_eq!(rows[0].n, 2);
        assert_eq!(rows[0].steps_mean, 16.0);
        assert_eq!(rows[0].success_mean, 0.5);
        assert_eq!(rows[1].group, "easy");
        assert_eq!(rows[1].steps_mean, 2.0);
        assert_eq!(rows[2].steps_mean, 30.0);
        // Updates of easy states: 2 + 30, overestimates 2.
        assert_eq!(rows[1].updates, 32);
        assert!((rows[1].overestimation - 2.0 / 32.0).abs() < 1e-12);
        assert!((rows[1].inconsistency - 4.0 / 32.0).abs() < 1e-12);
        assert_eq!(rows[2].updates, 0);
        assert_eq!(rows[2].overestimation, 0.0);
    }

    /// The summary computed value by value, as `summarize` did before it kept sums: the
    /// reference [`SummarySums`] must match bit for bit.
    fn summarize_by_values(records: &[TrialRecord], n_trials: u32) -> Vec<SummaryRow> {
        let mut by_trial: Vec<Vec<&TrialRecord>> = vec![Vec::new(); n_trials as usize];
        for r in records {
            if let Some(v) = by_trial.get_mut(r.trial as usize) {
                v.push(r);
            }
        }
        let mut rows = Vec::new();
        for (trial, recs) in by_trial.iter().enumerate() {
            for group in 0..5usize {
                let members: Vec<&&TrialRecord> = recs
                    .iter()
                    .filter(|r| group == 0 || r.class.index() == group - 1)
                    .collect();
                let steps = Estimate::of(members.iter().map(|r| r.steps as f64));
                let success = Estimate::of(members.iter().map(|r| r.solved as u8 as f64));
                let optimal = Estimate::of(members.iter().map(|r| r.optimal_steps as f64));
                let perceptual = Estimate::of(members.iter().map(|r| r.perceptual_actions as f64));
                let mut counts = UpdateCounts::default();
                for r in recs {
                    for c in (0..4).filter(|&c| group == 0 || c == group - 1) {
                        counts.updates += r.updates[c] as u64;
                        counts.overestimates += r.overestimates[c] as u64;
                        counts.suppressions += r.suppressions[c] as u64;
                        counts.labelled += r.labelled[c] as u64;
                        counts.inconsistent += r.inconsistent[c] as u64;
                    }
                }
                rows.push(SummaryRow::from_parts(
                    trial as u32,
                    group,
                    steps,
                    success,
                    optimal.mean,
                    perceptual.mean,
                    counts,
                ));
            }
        }
        rows
    }

    #[test]
    fn the_sums_give_the_rows_of_the_values_in_any_order() {
        use rand::seq::SliceRandom;
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(12);
        for n_trials in [1u32, 3, 40] {
            let mut records = Vec::new();
            for run in 0..37 {
                for trial in 0..n_trials + 1 {
                    let mut r = rec(run, trial, rng.random_range(0..4), 0, rng.random_bool(0.6));
                    r.steps = rng.random_range(0..301);
                    r.optimal_steps = rng.random_range(0..40);
                    r.perceptual_actions = rng.random_range(0..3000);
                    for c in 0..4 {
                        r.updates[c] = rng.random_range(0..30);
                        r.overestimates[c] = rng.random_range(0..30);
                        r.suppressions[c] = rng.random_range(0..30);
                        r.labelled[c] = rng.random_range(0..30);
                        r.inconsistent[c] = rng.random_range(0..30);
                    }
                    records.push(r);
                }
            }
            let expected = summarize_by_values(&records, n_trials);
            assert_eq!(summarize(&records, n_trials), expected);
            records.shuffle(&mut rng);
            let mut sums = SummarySums::new(n_trials);
            for part in records.chunks(13) {
                sums.add(part);
            }
            // Bit for bit, NaN-free: compare the serialized rows too.
            assert_eq!(format!("{:?}", sums.rows()), format!("{expected:?}"));
        }
    }

    #[test]
    fn a_csv_row_is_its_fields_joined_by_commas() {
        let mut r = rec(4_294_967_295, 0, 3, 10, false);
        r.updates = [0, 9, 10, 99];
        r.inconsistent = [100, 1_000_000, 7, 4_000_000_000];
        for r in [r, rec(3, 7, 2, 11, true)] {
            let mut row = Vec::new();
            r.write_csv_row(&mut row);
            assert_eq!(
                String::from_utf8(row).unwrap(),
                format!("{}\n", r.fields().join(","))
            );
        }
    }

    #[test]
    fn csv_fields_round_trip() {
        let r = rec(3, 7, 2, 11, true);
        let fields = r.fields();
        let refs: Vec<&str> = fields.iter().map(String::as_str).collect();
        assert_eq!(TrialRecord::from_fields(&refs).unwrap(), r);
        assert!(TrialRecord::from_fields(&refs[..5]).is_err());
    }
}
