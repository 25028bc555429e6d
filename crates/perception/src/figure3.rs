//! The deictic sensory-motor system of the paper's Figure 3 (Section 2.3), as reconstructed from
//! the paper's text and Ballard, Hayhoe, Pook & Rao (1997), Tables 3–4: an action marker (overt) and an
//! attention marker (perceptual), a 20-bit input vector, 8 overt and 6 perceptual actions.
//!
//! Every reading the figure leaves open is a field of [`Figure3Config`]; docs/model.md gives each
//! default and its source.

use crate::internal::{InternalAction, InternalState, SensoryMotor};
use deictic_blocks::{BlockId, Color, Object, PhysicalAction, Scene};
use serde::{Deserialize, Serialize};

/// The configuration `c ∈ C` of the Figure 3 system: what each marker is bound to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Bindings {
    /// The action marker (`+`): overt actions are performed relative to it.
    pub action: Object,
    /// The attention marker (`*`): moved by perceptual actions only.
    pub attention: Object,
}

impl Default for Bindings {
    /// Both markers on the table (the start of a trial with `start = "table"`; the default start
    /// binds them to the leftmost stack's top block, [`StartBindings`]).
    fn default() -> Self {
        Self {
            action: Object::Table,
            attention: Object::Table,
        }
    }
}

/// The order in which a to-color action scans for the first matching block (docs/model.md §4.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScanOrder {
    /// Stacks left to right, each from top to bottom (the default).
    #[default]
    LeftToRightTopDown,
    /// Stacks left to right, each from bottom to top.
    LeftToRightBottomUp,
    /// Stacks right to left, each from top to bottom.
    RightToLeftTopDown,
    /// Stacks right to left, each from bottom to top.
    RightToLeftBottomUp,
}

impl ScanOrder {
    /// Every scan order.
    pub const ALL: [ScanOrder; 4] = [
        ScanOrder::LeftToRightTopDown,
        ScanOrder::LeftToRightBottomUp,
        ScanOrder::RightToLeftTopDown,
        ScanOrder::RightToLeftBottomUp,
    ];
}

/// Which block of the requested color a to-color action chooses (docs/model.md §4.2). Section 2.3
/// says only that the system "chooses the first one it comes to".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ColorChoice {
    /// The first block of the color in [`ScanOrder`] (the default).
    #[default]
    First,
    /// The first clear block of the color in scan order; if none is clear, the first one.
    ClearFirst,
    /// The block of the color nearest to the moving marker's current block (stacks apart plus
    /// levels apart), ties by scan order; from the table or the held block, the first one.
    Nearest,
}

/// Which stack the attention marker's stack-top / stack-bottom actions move along.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StackReference {
    /// The attention marker's own stack (the default).
    #[default]
    OwnStack,
    /// The action marker's stack (the literal reading of the 1997 table).
    ActionMarkerStack,
}

/// What the 2-bit height aspect of a marked block reports (docs/model.md §3.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeightAspect {
    /// Blocks stacked above the marked block, 0–3 (3 = "3 or more"): Section 2.3's "the number of
    /// blocks stacked above the marked object" (the default).
    #[default]
    BlocksAbove,
    /// Blocks below the marked block (its level in the stack, 0 = on the table), 0–3: the 1997
    /// table's "stack-height (0, 1, 2, >2)" read as the height at which the block sits.
    BlocksBelow,
    /// Blocks in the marked block's stack besides itself, 0–3: the 1997 table's "stack-height"
    /// read as the height of the whole stack.
    StackSize,
}

/// What a marker on the table reports in its height aspect; every other local aspect of the table
/// is 0 (docs/model.md §3.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TableAspects {
    /// All seven bits 0 (the default).
    #[default]
    Blank,
    /// "Blocks stacked above" the table read as the blocks directly on it: the number of stacks,
    /// saturating at 3.
    StacksOnIt,
    /// "Blocks stacked above" the table read as every block on it: all placed blocks, saturating
    /// at 3.
    BlocksOnIt,
}

/// The relational bits when a marker is not on a placed block (docs/model.md §3.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RelationalRule {
    /// Only placed blocks are aligned, and both markers on the held block are vertically aligned
    /// (the default).
    #[default]
    PlacedOnly,
    /// As the default, and both markers on the same object (the table or the held block) are
    /// aligned both ways, as they are on the same placed block.
    SameObject,
}

/// Where the markers are when a new pile arrives (docs/model.md §2.3). The paper is silent; the
/// default was chosen by the identification study (docs/reproduction.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartBindings {
    /// Both markers on the table (the reconstruction's choice before the identification study).
    Table,
    /// Both markers on the top block of the leftmost stack, where a left-to-right look at the
    /// arriving pile first lands (the default).
    #[default]
    LeftmostTop,
    /// The action marker on the table, the attention marker on the leftmost stack's top block (a
    /// diagnostic: which marker's start matters).
    AttentionLeftmostTop,
    /// The action marker on the leftmost stack's top block, the attention marker on the table (a
    /// diagnostic: which marker's start matters).
    ActionLeftmostTop,
}

impl StartBindings {
    /// Every start rule.
    pub const ALL: [StartBindings; 4] = [
        StartBindings::Table,
        StartBindings::LeftmostTop,
        StartBindings::AttentionLeftmostTop,
        StartBindings::ActionLeftmostTop,
    ];
}

/// A group of input bits forced to 0: a diagnostic of what each aspect group is worth, not a
/// candidate for the paper's system (which has all 20 bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ablation {
    /// Nothing removed (the default).
    #[default]
    None,
    /// The 4 peripheral bits (0–3).
    Peripheral,
    /// The action marker's 7 local bits (4–10).
    ActionLocal,
    /// The attention marker's 7 local bits (11–17).
    AttentionLocal,
    /// The 2 relational bits (18–19).
    Relational,
}

impl Ablation {
    /// The bits kept: a mask over the 20 input bits.
    pub const fn mask(self) -> u32 {
        let all = (1 << 20) - 1;
        match self {
            Ablation::None => all,
            Ablation::Peripheral => all & !0xf,
            Ablation::ActionLocal => all & !(0x7f << 4),
            Ablation::AttentionLocal => all & !(0x7f << 11),
            Ablation::Relational => all & !(0x3 << 18),
        }
    }
}

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

fn is_true(value: &bool) -> bool {
    *value
}

fn yes() -> bool {
    true
}

/// The open choices of the Figure 3 system; docs/model.md §2–§4 gives each default and its source.
/// A field at its default is left out when the config is written, so configs written before the
/// field existed read and write the same.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Figure3Config {
    /// Scan order of the to-color actions.
    pub scan_order: ScanOrder,
    /// Whether a to-color action can find the held block (scanned after the stacks). Default: no.
    pub held_block_findable: bool,
    /// Stack the attention marker's top/bottom actions refer to.
    pub attention_stack: StackReference,
    /// Which block of a color a to-color action chooses.
    #[serde(skip_serializing_if = "is_default")]
    pub color_choice: ColorChoice,
    /// Whether the peripheral "color in scene" bits count the held block. Default: yes.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub held_in_scene: bool,
    /// What the height aspect reports.
    #[serde(skip_serializing_if = "is_default")]
    pub height: HeightAspect,
    /// What a marker on the table reports.
    #[serde(skip_serializing_if = "is_default")]
    pub table_aspects: TableAspects,
    /// The relational bits off placed blocks.
    #[serde(skip_serializing_if = "is_default")]
    pub relational: RelationalRule,
    /// The markers' bindings when a pile arrives. Always written: its default changed (from
    /// `"table"` to `"leftmost-top"`), so a written config says which one it ran.
    pub start: StartBindings,
    /// A bit group forced to 0 (a diagnostic).
    #[serde(skip_serializing_if = "is_default")]
    pub ablate: Ablation,
}

impl Default for Figure3Config {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Figure3Config {
    /// Every default choice (what `Default` gives), as a constant.
    pub const DEFAULT: Figure3Config = Figure3Config {
        scan_order: ScanOrder::LeftToRightTopDown,
        held_block_findable: false,
        attention_stack: StackReference::OwnStack,
        color_choice: ColorChoice::First,
        held_in_scene: true,
        height: HeightAspect::BlocksAbove,
        table_aspects: TableAspects::Blank,
        relational: RelationalRule::PlacedOnly,
        start: StartBindings::LeftmostTop,
        ablate: Ablation::None,
    };

    /// Whether the input bits are computed as with every default reading (the fast path of
    /// [`Figure3::packed`]); the action-side choices (scan order, color choice, stacks, start)
    /// do not change how bits are computed.
    #[inline]
    pub fn default_bits(&self) -> bool {
        self.held_in_scene
            && self.height == HeightAspect::BlocksAbove
            && self.table_aspects == TableAspects::Blank
            && self.relational == RelationalRule::PlacedOnly
            && self.ablate == Ablation::None
    }
}

/// A target of a marker-moving action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// The first block of this color in scan order.
    Color(Color),
    /// The table.
    Table,
    /// The top of the reference stack.
    StackTop,
    /// The bottom of the reference stack.
    StackBottom,
}

/// The 14 internal actions of Figure 3, in index order (overt 0–7, perceptual 8–13).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Figure3Action {
    /// Pick up the block under the action marker.
    Grasp = 0,
    /// Put the held block on the object under the action marker.
    Place = 1,
    /// Action marker to the first red block.
    ActionToRed = 2,
    /// Action marker to the green block.
    ActionToGreen = 3,
    /// Action marker to the first blue block.
    ActionToBlue = 4,
    /// Action marker to the table.
    ActionToTable = 5,
    /// Action marker to the top of its stack.
    ActionToTop = 6,
    /// Action marker to the bottom of its stack.
    ActionToBottom = 7,
    /// Attention marker to the first red block.
    AttentionToRed = 8,
    /// Attention marker to the green block.
    AttentionToGreen = 9,
    /// Attention marker to the first blue block.
    AttentionToBlue = 10,
    /// Attention marker to the table.
    AttentionToTable = 11,
    /// Attention marker to the top of its reference stack.
    AttentionToTop = 12,
    /// Attention marker to the bottom of its reference stack.
    AttentionToBottom = 13,
}

impl Figure3Action {
    /// All 14 actions in index order.
    pub const ALL: [Figure3Action; 14] = [
        Figure3Action::Grasp,
        Figure3Action::Place,
        Figure3Action::ActionToRed,
        Figure3Action::ActionToGreen,
        Figure3Action::ActionToBlue,
        Figure3Action::ActionToTable,
        Figure3Action::ActionToTop,
        Figure3Action::ActionToBottom,
        Figure3Action::AttentionToRed,
        Figure3Action::AttentionToGreen,
        Figure3Action::AttentionToBlue,
        Figure3Action::AttentionToTable,
        Figure3Action::AttentionToTop,
        Figure3Action::AttentionToBottom,
    ];

    /// The action with this index, if it is one of the 14.
    pub fn from_internal(action: InternalAction) -> Option<Self> {
        Self::ALL.get(action.index()).copied()
    }

    /// The internal action index.
    pub fn internal(self) -> InternalAction {
        InternalAction(self as u8)
    }

    /// The action's name, e.g. `action-to-green`.
    pub fn name(self) -> &'static str {
        match self {
            Figure3Action::Grasp => "grasp",
            Figure3Action::Place => "place",
            Figure3Action::ActionToRed => "action-to-red",
            Figure3Action::ActionToGreen => "action-to-green",
            Figure3Action::ActionToBlue => "action-to-blue",
            Figure3Action::ActionToTable => "action-to-table",
            Figure3Action::ActionToTop => "action-to-top",
            Figure3Action::ActionToBottom => "action-to-bottom",
            Figure3Action::AttentionToRed => "attention-to-red",
            Figure3Action::AttentionToGreen => "attention-to-green",
            Figure3Action::AttentionToBlue => "attention-to-blue",
            Figure3Action::AttentionToTable => "attention-to-table",
            Figure3Action::AttentionToTop => "attention-to-top",
            Figure3Action::AttentionToBottom => "attention-to-bottom",
        }
    }

    /// The marker-moving target of this action, if it moves a marker.
    pub const fn target(self) -> Option<Target> {
        use Figure3Action::*;
        Some(match self {
            Grasp | Place => return None,
            ActionToRed | AttentionToRed => Target::Color(Color::Red),
            ActionToGreen | AttentionToGreen => Target::Color(Color::Green),
            ActionToBlue | AttentionToBlue => Target::Color(Color::Blue),
            ActionToTable | AttentionToTable => Target::Table,
            ActionToTop | AttentionToTop => Target::StackTop,
            ActionToBottom | AttentionToBottom => Target::StackBottom,
        })
    }
}

/// [`Figure3Action::target`] of every action, by internal action index.
const TARGETS: [Option<Target>; 14] = {
    let mut targets = [None; 14];
    let mut i = 0;
    while i < 14 {
        targets[i] = Figure3Action::ALL[i].target();
        i += 1;
    }
    targets
};

/// The local aspects of one marker (7 bits in Figure 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct MarkerAspects {
    /// Color of the marked object; `None` for the table.
    pub color: Option<Color>,
    /// Whether the marked object is a block (shape bit; the table is not).
    pub is_block: bool,
    /// Blocks stacked above the marked object, saturating at 3 ("3 or more").
    pub blocks_above: u8,
    /// Whether the marked block sits directly on the table.
    pub on_table: bool,
    /// Whether the marked block is held.
    pub held: bool,
}

/// The 20-bit input vector of Figure 3 with its fields named. Bit layout (bit 0 first):
/// peripheral red, green, blue, object-in-hand (bits 0–3); action marker color (2 bits: 0 none,
/// 1 red, 2 green, 3 blue), shape, blocks above (2 bits), on table, held (bits 4–10); attention
/// marker likewise (bits 11–17); vertically aligned (18); horizontally aligned (19).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Observation {
    /// Peripheral: a red block is in the scene (on the table or held).
    pub red_in_scene: bool,
    /// Peripheral: a green block is in the scene.
    pub green_in_scene: bool,
    /// Peripheral: a blue block is in the scene.
    pub blue_in_scene: bool,
    /// Peripheral: the hand holds a block.
    pub object_in_hand: bool,
    /// Local aspects at the action marker.
    pub action: MarkerAspects,
    /// Local aspects at the attention marker.
    pub attention: MarkerAspects,
    /// Relational: both markers are on blocks of the same stack (or both on the held block).
    pub vertically_aligned: bool,
    /// Relational: both markers are on stacked blocks at the same height.
    pub horizontally_aligned: bool,
}

/// The 2-bit color code of Figure 3's local aspects: 0 none (the table), 1 red, 2 green, 3 blue.
pub(crate) fn color_code(color: Option<Color>) -> u32 {
    match color {
        None => 0,
        Some(Color::Red) => 1,
        Some(Color::Green) => 2,
        Some(Color::Blue) => 3,
    }
}

fn code_color(code: u32) -> Option<Color> {
    match code & 3 {
        1 => Some(Color::Red),
        2 => Some(Color::Green),
        3 => Some(Color::Blue),
        _ => None,
    }
}

impl MarkerAspects {
    /// The 7 bits (color low bits first, shape, blocks above, on table, held), bit 0 first.
    pub(crate) fn encode(&self) -> u32 {
        color_code(self.color)
            | (self.is_block as u32) << 2
            | (self.blocks_above.min(3) as u32) << 3
            | (self.on_table as u32) << 5
            | (self.held as u32) << 6
    }

    /// The aspects of 7 bits as [`MarkerAspects::encode`] packs them (higher bits ignored).
    pub(crate) fn decode(bits: u32) -> Self {
        Self {
            color: code_color(bits),
            is_block: bits >> 2 & 1 == 1,
            blocks_above: (bits >> 3 & 3) as u8,
            on_table: bits >> 5 & 1 == 1,
            held: bits >> 6 & 1 == 1,
        }
    }
}

impl Observation {
    /// Number of bits in the input vector.
    pub const BITS: u32 = 20;

    /// Packs the fields into the internal state.
    pub fn encode(&self) -> InternalState {
        InternalState(
            self.red_in_scene as u32
                | (self.green_in_scene as u32) << 1
                | (self.blue_in_scene as u32) << 2
                | (self.object_in_hand as u32) << 3
                | self.action.encode() << 4
                | self.attention.encode() << 11
                | (self.vertically_aligned as u32) << 18
                | (self.horizontally_aligned as u32) << 19,
        )
    }

    /// Unpacks an internal state of the Figure 3 system (bits above 19 are ignored).
    pub fn decode(state: InternalState) -> Self {
        let b = state.0;
        Self {
            red_in_scene: b & 1 == 1,
            green_in_scene: b >> 1 & 1 == 1,
            blue_in_scene: b >> 2 & 1 == 1,
            object_in_hand: b >> 3 & 1 == 1,
            action: MarkerAspects::decode(b >> 4 & 0x7f),
            attention: MarkerAspects::decode(b >> 11 & 0x7f),
            vertically_aligned: b >> 18 & 1 == 1,
            horizontally_aligned: b >> 19 & 1 == 1,
        }
    }

    /// The 20 bits as a string, bit 0 first, grouped peripheral | action | attention | relational.
    pub fn bit_string(&self) -> String {
        let b = self.encode().0;
        let bit = |i: u32| if b >> i & 1 == 1 { '1' } else { '0' };
        let group = |r: std::ops::Range<u32>| r.map(bit).collect::<String>();
        format!(
            "{} {} {} {}",
            group(0..4),
            group(4..11),
            group(11..18),
            group(18..20)
        )
    }
}

/// The Figure 3 sensory-motor system for the blocks world.
///
/// # Example
///
/// Moving the attention marker to the green block of `"gr b"` shows, in the 20 bits of the input
/// vector, a green block with one block on it.
///
/// ```
/// use deictic_blocks::{Color, Scene};
/// use deictic_perception::{Figure3, Figure3Action, Observation, SensoryMotor};
///
/// let sm = Figure3::default();
/// assert_eq!((sm.n_overt(), sm.n_perceptual()), (8, 6));
/// let scene: Scene = "gr b".parse().unwrap();
/// let start = sm.initial_config(&scene);
/// let looked = sm.configure(&scene, Figure3Action::AttentionToGreen.internal(), &start);
/// let state = sm.perceive(&scene, &looked);
/// assert!(state.0 < 1 << Observation::BITS);
/// let seen = Observation::decode(state);
/// assert_eq!(seen.attention.color, Some(Color::Green));
/// assert_eq!(seen.attention.blocks_above, 1);
/// assert!(seen.green_in_scene && seen.red_in_scene && seen.blue_in_scene);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Figure3 {
    /// The open choices.
    pub config: Figure3Config,
}

impl Figure3 {
    /// The system with the given choices.
    pub fn new(config: Figure3Config) -> Self {
        Self { config }
    }

    /// The local aspects of the object a marker is bound to, with every default reading.
    pub fn aspects(scene: &Scene, object: Object) -> MarkerAspects {
        MarkerAspects::decode(marker_bits(scene, object, &Figure3Config::DEFAULT).0)
    }

    /// The full observation (before packing) of a scene under bindings, with every default
    /// reading: the fields of [`Figure3::packed`].
    pub fn observe(scene: &Scene, bindings: &Bindings) -> Observation {
        Observation::decode(Self::packed(scene, bindings))
    }

    /// The 20 bits of Figure 3 for a scene under bindings with every default reading, computed
    /// without the intermediate [`Observation`] (each marker's position is read once): `P(s, c)`,
    /// the hot path of every learner. [`Figure3::bits`] gives the bits under other readings.
    #[inline]
    pub fn packed(scene: &Scene, bindings: &Bindings) -> InternalState {
        // The one bit computation with the defaults as constants, so that their branches fold away.
        bits_with(scene, bindings, &Figure3Config::DEFAULT)
    }

    /// `P(s, c)` with this system's choices: [`Figure3::packed`] when every bit-level choice is
    /// at its default, else the general computation (docs/model.md §3).
    #[inline]
    pub fn bits(&self, scene: &Scene, bindings: &Bindings) -> InternalState {
        if self.config.default_bits() {
            Self::packed(scene, bindings)
        } else {
            bits_with(scene, bindings, &self.config)
        }
    }

    /// The observation (fields named) with this system's choices.
    pub fn observation(&self, scene: &Scene, bindings: &Bindings) -> Observation {
        Observation::decode(self.bits(scene, bindings))
    }

    /// The first block of `color` in scan order, if any (the held block last, if findable).
    #[inline]
    pub fn find_color(&self, scene: &Scene, color: Color) -> Option<BlockId> {
        if color == Color::Green {
            // The only green block, if there is one, is the first in every scan order when it is
            // placed; held, no placed block is green. No scan (docs/performance.md, 2026-12-24).
            if let Some(g) = scene.green_block() {
                return match scene.position(g) {
                    Some(_) => Some(g),
                    None => self.findable_held(scene, color),
                };
            }
        }
        // Plain loops, not a `flat_map` iterator chain or a closure-taking scan: this is on every
        // to-color action (docs/performance.md).
        let colors = scene.colors();
        let matches = |b: &BlockId| colors.get(b.0 as usize) == Some(&color);
        let stacks = scene.stacks();
        let found = match self.config.scan_order {
            ScanOrder::LeftToRightTopDown => stacks
                .iter()
                .find_map(|s| s.iter().rev().find(|b| matches(b))),
            ScanOrder::LeftToRightBottomUp => {
                stacks.iter().find_map(|s| s.iter().find(|b| matches(b)))
            }
            ScanOrder::RightToLeftTopDown => stacks
                .iter()
                .rev()
                .find_map(|s| s.iter().rev().find(|b| matches(b))),
            ScanOrder::RightToLeftBottomUp => stacks
                .iter()
                .rev()
                .find_map(|s| s.iter().find(|b| matches(b))),
        };
        found.copied().or_else(|| self.findable_held(scene, color))
    }

    /// The block a to-color action moving a marker now on `from` binds to, under the configured
    /// [`ColorChoice`]; `None` if no block of the color can be found.
    #[inline]
    pub fn choose_color(&self, scene: &Scene, color: Color, from: Object) -> Option<BlockId> {
        match self.config.color_choice {
            ColorChoice::First => self.find_color(scene, color),
            ColorChoice::ClearFirst => self
                .scan(scene, |b| {
                    scene.color(b) == color && scene.is_clear(Object::Block(b))
                })
                .or_else(|| self.find_color(scene, color)),
            ColorChoice::Nearest => {
                let Some((fs, fh)) = (match from {
                    Object::Block(b) => scene.position(b),
                    Object::Table => None,
                }) else {
                    return self.find_color(scene, color);
                };
                let mut best: Option<(usize, BlockId)> = None;
                self.scan(scene, |b| {
                    if scene.color(b) == color {
                        let (s, h) = scene.position(b).expect("scanned blocks are placed");
                        let d = s.abs_diff(fs) + h.abs_diff(fh);
                        if best.is_none_or(|(bd, _)| d < bd) {
                            best = Some((d, b));
                        }
                    }
                    false
                });
                best.map(|(_, b)| b)
                    .or_else(|| self.findable_held(scene, color))
            }
        }
    }

    /// The held block, if it has `color` and the held block is findable.
    fn findable_held(&self, scene: &Scene, color: Color) -> Option<BlockId> {
        scene
            .held()
            .filter(|&h| self.config.held_block_findable && scene.color(h) == color)
    }

    /// The first placed block in scan order for which `hit` holds.
    #[inline]
    fn scan(&self, scene: &Scene, mut hit: impl FnMut(BlockId) -> bool) -> Option<BlockId> {
        // Plain loops, not a `flat_map` iterator chain (docs/performance.md).
        let stacks = scene.stacks();
        let mut in_stack = |s: &Vec<BlockId>, top_down: bool| {
            if top_down {
                s.iter().rev().copied().find(|&b| hit(b))
            } else {
                s.iter().copied().find(|&b| hit(b))
            }
        };
        match self.config.scan_order {
            ScanOrder::LeftToRightTopDown => stacks.iter().find_map(|s| in_stack(s, true)),
            ScanOrder::LeftToRightBottomUp => stacks.iter().find_map(|s| in_stack(s, false)),
            ScanOrder::RightToLeftTopDown => stacks.iter().rev().find_map(|s| in_stack(s, true)),
            ScanOrder::RightToLeftBottomUp => stacks.iter().rev().find_map(|s| in_stack(s, false)),
        }
    }

    /// Where a marker now on `from` goes for `target`, moving along the stack of `reference`;
    /// `None` if the action fails (the binding then stays).
    #[inline]
    pub(crate) fn retarget(
        &self,
        scene: &Scene,
        target: Target,
        from: Object,
        reference: Object,
    ) -> Option<Object> {
        match target {
            Target::Table => Some(Object::Table),
            Target::Color(c) => self.choose_color(scene, c, from).map(Object::Block),
            Target::StackTop | Target::StackBottom => {
                let Object::Block(b) = reference else {
                    return None;
                };
                let (stack, _) = scene.position(b)?;
                let stack = &scene.stacks()[stack];
                let end = if target == Target::StackTop {
                    stack.last()
                } else {
                    stack.first()
                };
                end.copied().map(Object::Block)
            }
        }
    }
}

/// The 20 bits of Figure 3 for a scene under bindings with the bit-level readings of `c`
/// (peripheral bits and the held block, height aspect, table aspects, relational rule, ablation;
/// docs/model.md §3). Inlined everywhere, so that [`Figure3::packed`], which passes the defaults
/// as constants, keeps none of their branches.
#[inline(always)]
fn bits_with(scene: &Scene, bindings: &Bindings, c: &Figure3Config) -> InternalState {
    let (action, pa) = marker_bits(scene, bindings.action, c);
    let (attention, pt) = marker_bits(scene, bindings.attention, c);
    let (vertical, horizontal) = relation(pa, pt, c.relational);
    let in_scene = |color: Color| {
        if c.held_in_scene {
            scene.has_color(color)
        } else {
            scene
                .stacks()
                .iter()
                .flatten()
                .any(|&b| scene.color(b) == color)
        }
    };
    let bits = in_scene(Color::Red) as u32
        | (in_scene(Color::Green) as u32) << 1
        | (in_scene(Color::Blue) as u32) << 2
        | (scene.held().is_some() as u32) << 3
        | action << 4
        | attention << 11
        | (vertical as u32) << 18
        | (horizontal as u32) << 19;
    InternalState(bits & c.ablate.mask())
}

/// Where a marked object is, for the relational bits: `None` for the table, `Some(None)` for the
/// held block, `Some(Some((stack, height)))` for a placed block.
pub(crate) type Place = Option<Option<(usize, usize)>>;

/// The two relational bits of Figure 3 (vertical, horizontal alignment) between two markers at
/// places `a` and `b` under `rule` (docs/model.md §3.4); symmetric in `a` and `b`.
#[inline(always)]
pub(crate) fn relation(a: Place, b: Place, rule: RelationalRule) -> (bool, bool) {
    let same_object = rule == RelationalRule::SameObject;
    match (a, b) {
        (Some(Some((sa, ha))), Some(Some((sb, hb)))) => (sa == sb, ha == hb),
        (Some(None), Some(None)) => (true, same_object),
        (None, None) if same_object => (true, true),
        _ => (false, false),
    }
}

/// The 7 local-aspect bits of a marker on `object` (as [`MarkerAspects::encode`]) under the height
/// and table readings of `c`, and, for a block, its position (`None` inside if held).
#[inline(always)]
pub(crate) fn marker_bits(scene: &Scene, object: Object, c: &Figure3Config) -> (u32, Place) {
    match object {
        Object::Table => {
            let n = match c.table_aspects {
                TableAspects::Blank => 0,
                TableAspects::StacksOnIt => scene.stacks().len(),
                TableAspects::BlocksOnIt => scene.stacks().iter().map(Vec::len).sum(),
            };
            ((n.min(3) as u32) << 3, None)
        }
        Object::Block(b) => {
            let position = scene.position(b);
            let (height, on_table) = match position {
                Some((i, h)) => {
                    let len = scene.stacks()[i].len();
                    let height = match c.height {
                        HeightAspect::BlocksAbove => len - h - 1,
                        HeightAspect::BlocksBelow => h,
                        HeightAspect::StackSize => len - 1,
                    };
                    (height.min(3), h == 0)
                }
                None => (0, false),
            };
            let held = position.is_none() && scene.held() == Some(b);
            let bits = color_code(Some(scene.color(b)))
                | 1 << 2
                | (height as u32) << 3
                | (on_table as u32) << 5
                | (held as u32) << 6;
            (bits, Some(position))
        }
    }
}

impl SensoryMotor<Scene> for Figure3 {
    type Config = Bindings;
    type External = PhysicalAction;

    #[inline]
    fn n_overt(&self) -> usize {
        8
    }

    #[inline]
    fn n_perceptual(&self) -> usize {
        6
    }

    fn action_name(&self, action: InternalAction) -> &'static str {
        Figure3Action::from_internal(action).map_or("unknown", Figure3Action::name)
    }

    /// Both markers on the table, or one or both on the leftmost stack's top block
    /// ([`StartBindings`]).
    fn initial_config(&self, state: &Scene) -> Bindings {
        match self.config.start {
            StartBindings::Table => Bindings::default(),
            start => {
                let top = state
                    .stacks()
                    .first()
                    .and_then(|s| s.last())
                    .map_or(Object::Table, |&b| Object::Block(b));
                let on = |yes: bool| if yes { top } else { Object::Table };
                Bindings {
                    action: on(start != StartBindings::AttentionLeftmostTop),
                    attention: on(start != StartBindings::ActionLeftmostTop),
                }
            }
        }
    }

    /// [`Figure3::bits`].
    #[inline]
    fn perceive(&self, state: &Scene, config: &Bindings) -> InternalState {
        self.bits(state, config)
    }

    fn configure(&self, state: &Scene, action: InternalAction, config: &Bindings) -> Bindings {
        let Some(&Some(target)) = TARGETS.get(action.index()) else {
            return *config;
        };
        let mut next = *config;
        if self.is_overt(action) {
            if let Some(o) = self.retarget(state, target, config.action, config.action) {
                next.action = o;
            }
        } else {
            let reference = match self.config.attention_stack {
                StackReference::OwnStack => config.attention,
                StackReference::ActionMarkerStack => config.action,
            };
            if let Some(o) = self.retarget(state, target, config.attention, reference) {
                next.attention = o;
            }
        }
        next
    }

    #[inline]
    fn motor(&self, action: InternalAction, config: &Bindings) -> PhysicalAction {
        match Figure3Action::from_internal(action) {
            Some(Figure3Action::Grasp) => PhysicalAction::Grasp(config.action),
            Some(Figure3Action::Place) => PhysicalAction::Place(config.action),
            _ => PhysicalAction::NoOp,
        }
    }

    fn configurations(&self, state: &Scene) -> Vec<Bindings> {
        let objects: Vec<Object> = std::iter::once(Object::Table)
            .chain((0..state.n_blocks()).map(|b| Object::Block(BlockId(b as u16))))
            .collect();
        let mut out = Vec::with_capacity(objects.len() * objects.len());
        for &action in &objects {
            for &attention in &objects {
                out.push(Bindings { action, attention });
            }
        }
        out
    }

    /// Perceptual actions move only the attention marker: every configuration with `config`'s
    /// action marker, attention on the table first, then on each block in id order.
    fn perceptual_configurations(&self, state: &Scene, config: &Bindings) -> Vec<Bindings> {
        std::iter::once(Object::Table)
            .chain((0..state.n_blocks()).map(|b| Object::Block(BlockId(b as u16))))
            .map(|attention| Bindings {
                action: config.action,
                attention,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_decode_round_trip_on_every_bit_pattern_of_a_marker() {
        for bits in 0..(1u32 << 20) {
            let obs = Observation::decode(InternalState(bits));
            assert_eq!(obs.encode(), InternalState(bits));
        }
    }

    /// The observation field by field from `Scene`'s public accessors (an independent reading of
    /// Figure 3, not the packing code under test).
    fn reference_observation(scene: &Scene, c: &Bindings) -> Observation {
        let aspects = |o: Object| match o {
            Object::Table => MarkerAspects::default(),
            Object::Block(b) => MarkerAspects {
                color: Some(scene.color(b)),
                is_block: true,
                blocks_above: scene.blocks_above(b).min(3) as u8,
                on_table: matches!(scene.position(b), Some((_, 0))),
                held: scene.held() == Some(b),
            },
        };
        let place = |o: Object| match o {
            Object::Table => None,
            Object::Block(b) => Some(scene.position(b)),
        };
        let (pa, pt) = (place(c.action), place(c.attention));
        Observation {
            red_in_scene: scene.has_color(Color::Red),
            green_in_scene: scene.has_color(Color::Green),
            blue_in_scene: scene.has_color(Color::Blue),
            object_in_hand: scene.held().is_some(),
            action: aspects(c.action),
            attention: aspects(c.attention),
            vertically_aligned: match (pa, pt) {
                (Some(Some((sa, _))), Some(Some((st, _)))) => sa == st,
                (Some(None), Some(None)) => true,
                _ => false,
            },
            horizontally_aligned: matches!(
                (pa, pt),
                (Some(Some((_, ha))), Some(Some((_, ht)))) if ha == ht
            ),
        }
    }

    #[test]
    fn perceive_packs_exactly_the_observation_in_every_configuration() {
        let sm = Figure3::default();
        let mut scene: Scene = "rgb gr b".parse().unwrap();
        let mut checked = 0;
        // Every configuration of the scene, then of the scene with a block held.
        for grasp in [None, Some(Object::Block(BlockId(5)))] {
            if let Some(o) = grasp {
                assert!(scene.grasp(o));
            }
            for c in sm.configurations(&scene) {
                let expected = reference_observation(&scene, &c);
                assert_eq!(Figure3::observe(&scene, &c), expected, "{c:?}");
                assert_eq!(sm.perceive(&scene, &c), expected.encode(), "{c:?}");
                checked += 1;
            }
        }
        assert_eq!(checked, 2 * 7 * 7);
    }

    #[test]
    fn to_color_fails_and_keeps_binding_when_color_is_absent() {
        let scene: Scene = "gr g".parse().unwrap();
        let sm = Figure3::default();
        let c = Bindings {
            action: Object::Block(BlockId(0)),
            attention: Object::Table,
        };
        let next = sm.configure(&scene, Figure3Action::ActionToBlue.internal(), &c);
        assert_eq!(next, c);
    }

    fn system(config: Figure3Config) -> Figure3 {
        Figure3::new(config)
    }

    fn on(action: Object, attention: Object) -> Bindings {
        Bindings { action, attention }
    }

    const B: fn(u16) -> Object = |i| Object::Block(BlockId(i));

    #[test]
    fn only_the_bit_level_choices_leave_the_fast_path() {
        let d = Figure3Config::default();
        assert_eq!(d, Figure3Config::DEFAULT);
        assert!(d.default_bits());
        // Choices of where markers go do not change how bits are computed.
        let moves = Figure3Config {
            scan_order: ScanOrder::RightToLeftBottomUp,
            color_choice: ColorChoice::Nearest,
            held_block_findable: true,
            attention_stack: StackReference::ActionMarkerStack,
            start: StartBindings::Table,
            ..d
        };
        assert!(moves.default_bits(), "{moves:?}");
        // Every bit-level choice does, and then gives other bits somewhere: "rgr b" with the
        // only blue block held.
        let mut scene: Scene = "rgr b".parse().unwrap();
        assert!(scene.grasp(B(3)));
        for c in [
            Figure3Config {
                held_in_scene: false,
                ..d
            },
            Figure3Config {
                height: HeightAspect::StackSize,
                ..d
            },
            Figure3Config {
                table_aspects: TableAspects::StacksOnIt,
                ..d
            },
            Figure3Config {
                relational: RelationalRule::SameObject,
                ..d
            },
            Figure3Config {
                ablate: Ablation::Relational,
                ..d
            },
        ] {
            assert!(!c.default_bits(), "{c:?}");
            let sm = Figure3::new(c);
            assert!(
                sm.configurations(&scene)
                    .iter()
                    .any(|b| sm.perceive(&scene, b) != Figure3::packed(&scene, b)),
                "{c:?} changes no bit"
            );
        }
    }

    #[test]
    fn the_peripheral_bits_can_leave_the_held_block_out() {
        // "r g": red block 0 alone in its stack; held, it leaves no red on the table.
        let mut scene: Scene = "r g".parse().unwrap();
        assert!(scene.grasp(B(0)));
        let counted = Figure3::default().observation(&scene, &Bindings::default());
        assert!(counted.red_in_scene && counted.object_in_hand);
        let left_out = system(Figure3Config {
            held_in_scene: false,
            ..Figure3Config::default()
        })
        .observation(&scene, &Bindings::default());
        assert!(!left_out.red_in_scene && left_out.green_in_scene && left_out.object_in_hand);
    }

    #[test]
    fn the_height_aspect_reads_above_below_or_stack_size() {
        // One stack r (bottom), g, b (top): the green block has 1 above, 1 below, 2 others.
        let scene: Scene = "rgb".parse().unwrap();
        let g = on(B(1), Object::Table);
        let height = |h| {
            system(Figure3Config {
                height: h,
                ..Figure3Config::default()
            })
            .observation(&scene, &g)
            .action
            .blocks_above
        };
        assert_eq!(height(HeightAspect::BlocksAbove), 1);
        assert_eq!(height(HeightAspect::BlocksBelow), 1);
        assert_eq!(height(HeightAspect::StackSize), 2);
        let top = on(B(2), Object::Table);
        let sm = |h| {
            system(Figure3Config {
                height: h,
                ..Figure3Config::default()
            })
        };
        assert_eq!(
            sm(HeightAspect::BlocksAbove)
                .observation(&scene, &top)
                .action
                .blocks_above,
            0
        );
        assert_eq!(
            sm(HeightAspect::BlocksBelow)
                .observation(&scene, &top)
                .action
                .blocks_above,
            2
        );
    }

    #[test]
    fn the_table_can_report_what_stands_on_it() {
        // Three stacks, four blocks.
        let scene: Scene = "r gb b".parse().unwrap();
        // The action marker's aspects, on the table, with the table reporting `t`.
        let table = |t, scene: &Scene| {
            system(Figure3Config {
                table_aspects: t,
                ..Figure3Config::default()
            })
            .observation(scene, &Bindings::default())
            .action
        };
        assert_eq!(table(TableAspects::Blank, &scene), MarkerAspects::default());
        assert_eq!(table(TableAspects::StacksOnIt, &scene).blocks_above, 3);
        assert_eq!(table(TableAspects::BlocksOnIt, &scene).blocks_above, 3);
        let two: Scene = "rg".parse().unwrap();
        assert_eq!(table(TableAspects::StacksOnIt, &two).blocks_above, 1);
        assert_eq!(table(TableAspects::BlocksOnIt, &two).blocks_above, 2);
        assert!(!table(TableAspects::BlocksOnIt, &two).is_block);
    }

    #[test]
    fn same_object_relational_rule_aligns_markers_on_the_table_or_the_held_block() {
        let mut scene: Scene = "rg b".parse().unwrap();
        let sm = system(Figure3Config {
            relational: RelationalRule::SameObject,
            ..Figure3Config::default()
        });
        let both_table = sm.observation(&scene, &Bindings::default());
        assert!(both_table.vertically_aligned && both_table.horizontally_aligned);
        let default = Figure3::default().observation(&scene, &Bindings::default());
        assert!(!default.vertically_aligned && !default.horizontally_aligned);
        assert!(scene.grasp(B(2)));
        let held = sm.observation(&scene, &on(B(2), B(2)));
        assert!(held.vertically_aligned && held.horizontally_aligned);
        let default = Figure3::default().observation(&scene, &on(B(2), B(2)));
        assert!(default.vertically_aligned && !default.horizontally_aligned);
    }

    #[test]
    fn scan_orders_and_color_choices_pick_the_documented_block() {
        // Stacks: [r0, g1, r2] (r2 on top), [b3], [r4]; the red blocks are 0, 2 and 4.
        let scene: Scene = "rgr b r".parse().unwrap();
        let pick = |scan_order, color_choice, from| {
            system(Figure3Config {
                scan_order,
                color_choice,
                ..Figure3Config::default()
            })
            .choose_color(&scene, Color::Red, from)
        };
        use ColorChoice::*;
        use ScanOrder::*;
        let t = Object::Table;
        assert_eq!(pick(LeftToRightTopDown, First, t), Some(BlockId(2)));
        assert_eq!(pick(LeftToRightBottomUp, First, t), Some(BlockId(0)));
        assert_eq!(pick(RightToLeftTopDown, First, t), Some(BlockId(4)));
        assert_eq!(pick(RightToLeftBottomUp, First, t), Some(BlockId(4)));
        // Clear first: bottom-up finds r0 first, but r2 is the first clear red block.
        assert_eq!(pick(LeftToRightBottomUp, ClearFirst, t), Some(BlockId(2)));
        // Nearest to the blue block b3 (stack 1, level 0): r4 and r0 are 1 apart, r2 3; ties by
        // scan order (left to right: r0).
        assert_eq!(pick(LeftToRightTopDown, Nearest, B(3)), Some(BlockId(0)));
        assert_eq!(pick(RightToLeftTopDown, Nearest, B(3)), Some(BlockId(4)));
        // From the green block (stack 0, level 1): r0 and r2 are 1 apart; top-down sees r2 first.
        assert_eq!(pick(LeftToRightTopDown, Nearest, B(1)), Some(BlockId(2)));
        // From the table: as First.
        assert_eq!(pick(LeftToRightBottomUp, Nearest, t), Some(BlockId(0)));
        // The to-color action uses the moving marker's own position.
        let sm = system(Figure3Config {
            color_choice: Nearest,
            ..Figure3Config::default()
        });
        let next = sm.configure(
            &scene,
            Figure3Action::AttentionToRed.internal(),
            &on(t, B(3)),
        );
        assert_eq!(next, on(t, B(0)));
    }

    #[test]
    fn the_green_shortcut_finds_the_block_the_scan_finds() {
        // `find_color` takes the only green block without scanning; the scan of `choose_color`'s
        // other rules is the definition. Piles with outliers, none or two green blocks, a held
        // block of each color, every scan order, with and without a findable held block.
        use deictic_blocks::PileGenerator;
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(24);
        let generator = PileGenerator::Outliers {
            n_blocks: 4,
            min_outliers: 0,
            max_outliers: 6,
        };
        let mut scenes: Vec<Scene> = ["rb r", "gr bg", "g", "r b"]
            .iter()
            .map(|t| t.parse().unwrap())
            .collect();
        scenes.extend((0..300).map(|_| generator.generate(&mut rng)));
        for mut scene in scenes {
            for held in [false, true] {
                if held {
                    // Grasp a random top block (with the marker on it).
                    let tops: Vec<BlockId> =
                        scene.stacks().iter().map(|s| s[s.len() - 1]).collect();
                    let pick = tops[rng.random_range(0..tops.len())];
                    assert!(scene.grasp(Object::Block(pick)));
                }
                for scan_order in [
                    ScanOrder::LeftToRightTopDown,
                    ScanOrder::LeftToRightBottomUp,
                    ScanOrder::RightToLeftTopDown,
                    ScanOrder::RightToLeftBottomUp,
                ] {
                    for held_block_findable in [false, true] {
                        let sm = system(Figure3Config {
                            scan_order,
                            held_block_findable,
                            ..Figure3Config::default()
                        });
                        for color in [Color::Red, Color::Green, Color::Blue] {
                            let scanned = sm
                                .scan(&scene, |b| scene.color(b) == color)
                                .or_else(|| sm.findable_held(&scene, color));
                            assert_eq!(sm.find_color(&scene, color), scanned, "{scene}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn start_bindings_are_the_table_or_the_leftmost_top_block() {
        let scene: Scene = "rg b".parse().unwrap();
        // The default: both markers on the leftmost stack's top block (g, block 1).
        assert_eq!(Figure3::default().initial_config(&scene), on(B(1), B(1)));
        // With no stack at all (everything in the hand is impossible with several blocks, so
        // this only happens for an empty table), the table.
        let empty = Scene::new(vec![Color::Green], vec![], Some(BlockId(0))).unwrap();
        assert_eq!(
            Figure3::default().initial_config(&empty),
            Bindings::default()
        );
        let only = |start| {
            system(Figure3Config {
                start,
                ..Figure3Config::default()
            })
            .initial_config(&scene)
        };
        assert_eq!(
            only(StartBindings::AttentionLeftmostTop),
            on(Object::Table, B(1))
        );
        assert_eq!(
            only(StartBindings::ActionLeftmostTop),
            on(B(1), Object::Table)
        );
        assert_eq!(only(StartBindings::Table), Bindings::default());
    }

    #[test]
    fn ablations_zero_exactly_their_bit_group() {
        let scene: Scene = "rgb gr b".parse().unwrap();
        // Both markers at level 1 of different stacks: horizontally aligned.
        let c = on(B(1), B(4));
        let full = Figure3::packed(&scene, &c).0;
        for (ablate, group) in [
            (Ablation::Peripheral, 0xfu32),
            (Ablation::ActionLocal, 0x7f << 4),
            (Ablation::AttentionLocal, 0x7f << 11),
            (Ablation::Relational, 0x3 << 18),
        ] {
            let bits = system(Figure3Config {
                ablate,
                ..Figure3Config::default()
            })
            .perceive(&scene, &c)
            .0;
            assert_eq!(bits, full & !group, "{ablate:?}");
            assert_ne!(full & group, 0, "the scene sets some bit of {ablate:?}");
        }
    }

    #[test]
    fn a_config_written_with_defaults_omits_the_new_fields() {
        let text = toml::to_string(&Figure3Config::default()).unwrap();
        assert_eq!(
            text,
            "scan_order = \"left-to-right-top-down\"\nheld_block_findable = false\nattention_stack = \"own-stack\"\nstart = \"leftmost-top\"\n"
        );
        let back: Figure3Config = toml::from_str("").unwrap();
        assert_eq!(back, Figure3Config::default());
        let other: Figure3Config =
            toml::from_str("held_in_scene = false\nheight = \"stack-size\"").unwrap();
        assert!(!other.held_in_scene && other.height == HeightAspect::StackSize);
    }
}
