//! The deictic sensory-motor system of the paper's Figure 3 (Section 2.3), as reconstructed in
//! SPEC §5 from Ballard, Hayhoe, Pook & Rao (1997), Tables 3–4: an action marker (overt) and an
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
    /// Both markers on the table, as at the start of every trial.
    fn default() -> Self {
        Self {
            action: Object::Table,
            attention: Object::Table,
        }
    }
}

/// The order in which a to-color action scans for the first matching block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScanOrder {
    /// Stacks left to right, each from top to bottom (the default).
    #[default]
    LeftToRightTopDown,
    /// Stacks left to right, each from bottom to top.
    LeftToRightBottomUp,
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

/// The open choices of the Figure 3 system (SPEC §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Figure3Config {
    /// Scan order of the to-color actions.
    pub scan_order: ScanOrder,
    /// Whether a to-color action can find the held block (scanned after the stacks). Default: no.
    pub held_block_findable: bool,
    /// Stack the attention marker's top/bottom actions refer to.
    pub attention_stack: StackReference,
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

fn color_code(color: Option<Color>) -> u32 {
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
    fn encode(&self) -> u32 {
        color_code(self.color)
            | (self.is_block as u32) << 2
            | (self.blocks_above.min(3) as u32) << 3
            | (self.on_table as u32) << 5
            | (self.held as u32) << 6
    }

    fn decode(bits: u32) -> Self {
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

    /// The local aspects of the object a marker is bound to.
    pub fn aspects(scene: &Scene, object: Object) -> MarkerAspects {
        MarkerAspects::decode(marker_bits(scene, object).0)
    }

    /// The full observation (before packing) of a scene under bindings: the fields of
    /// [`Figure3::packed`].
    pub fn observe(scene: &Scene, bindings: &Bindings) -> Observation {
        Observation::decode(Self::packed(scene, bindings))
    }

    /// The 20 bits of Figure 3 for a scene under bindings, computed without the intermediate
    /// [`Observation`] (each marker's position is read once): `P(s, c)`, the hot path of every
    /// learner, and the one place the bits are computed.
    #[inline]
    pub fn packed(scene: &Scene, bindings: &Bindings) -> InternalState {
        let (action, pa) = marker_bits(scene, bindings.action);
        let (attention, pt) = marker_bits(scene, bindings.attention);
        let (vertical, horizontal) = match (pa, pt) {
            (Some(Some((sa, ha))), Some(Some((st, ht)))) => (sa == st, ha == ht),
            (Some(None), Some(None)) => (true, false),
            _ => (false, false),
        };
        InternalState(
            scene.has_color(Color::Red) as u32
                | (scene.has_color(Color::Green) as u32) << 1
                | (scene.has_color(Color::Blue) as u32) << 2
                | (scene.held().is_some() as u32) << 3
                | action << 4
                | attention << 11
                | (vertical as u32) << 18
                | (horizontal as u32) << 19,
        )
    }

    /// The first block of `color` in scan order, if any.
    #[inline]
    pub fn find_color(&self, scene: &Scene, color: Color) -> Option<BlockId> {
        // Plain loops: the `flat_map` iterator chain cost about twice as many instructions.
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
        };
        found.copied().or_else(|| {
            scene
                .held()
                .filter(|&h| self.config.held_block_findable && scene.color(h) == color)
        })
    }

    /// Where a marker goes for `target`, moving along the stack of `reference`; `None` if the
    /// action fails (the binding then stays).
    #[inline]
    fn retarget(&self, scene: &Scene, target: Target, reference: Object) -> Option<Object> {
        match target {
            Target::Table => Some(Object::Table),
            Target::Color(c) => self.find_color(scene, c).map(Object::Block),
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

/// The 7 local-aspect bits of a marker on `object` (as [`MarkerAspects::encode`]) and, for a
/// block, its position (`None` inside if held).
#[inline]
fn marker_bits(scene: &Scene, object: Object) -> (u32, Option<Option<(usize, usize)>>) {
    match object {
        Object::Table => (0, None),
        Object::Block(b) => {
            let position = scene.position(b);
            let (above, on_table) = match position {
                Some((i, h)) => ((scene.stacks()[i].len() - h - 1).min(3), h == 0),
                None => (0, false),
            };
            let held = position.is_none() && scene.held() == Some(b);
            let bits = color_code(Some(scene.color(b)))
                | 1 << 2
                | (above as u32) << 3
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

    fn initial_config(&self, _state: &Scene) -> Bindings {
        Bindings::default()
    }

    /// [`Figure3::packed`].
    #[inline]
    fn perceive(&self, state: &Scene, config: &Bindings) -> InternalState {
        Self::packed(state, config)
    }

    fn configure(&self, state: &Scene, action: InternalAction, config: &Bindings) -> Bindings {
        let Some(&Some(target)) = TARGETS.get(action.index()) else {
            return *config;
        };
        let mut next = *config;
        if self.is_overt(action) {
            if let Some(o) = self.retarget(state, target, config.action) {
                next.action = o;
            }
        } else {
            let reference = match self.config.attention_stack {
                StackReference::OwnStack => config.attention,
                StackReference::ActionMarkerStack => config.action,
            };
            if let Some(o) = self.retarget(state, target, reference) {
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
}
