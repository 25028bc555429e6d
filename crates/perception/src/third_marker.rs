//! A sensory-motor system beyond Figure 3: the Figure 3 system plus a third marker, a second
//! attention marker (Section 2.3: "the sensory-motor system could be expanded to allow the system
//! to register features of three blocks (for example, by adding an additional marker)").
//!
//! Its internal state is Figure 3's 20 bits, the new marker's 7 local aspects and 4 relational
//! bits (31 bits); its actions are Figure 3's 14 and the new marker's 6 perceptual actions (8 overt
//! and 12 perceptual). [`ThirdMarker`] runs on a [`Scene`]; [`TwoAttentionView`] is the same system
//! seen from the consistency analysis's [`MarkedBlocks`](crate::marked::MarkedBlocks), where the
//! configuration is the two attention markers. docs/model.md, section 3.7, defines it.

use crate::figure3::{
    marker_bits, relation, Bindings, Figure3, Figure3Action, Figure3Config, MarkerAspects,
    Observation, StackReference,
};
use crate::internal::{InternalAction, InternalState, SensoryMotor};
use crate::marked::MarkedScene;
use deictic_blocks::{BlockId, Object, PhysicalAction, Scene};

/// The configuration of the three-marker system: Figure 3's two markers and the second attention
/// marker, each bound to one block or to the table (Section 2.3: "the configuration ... is
/// defined by its marker bindings").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ThreeBindings {
    /// The action marker (`+`), as in Figure 3.
    pub action: Object,
    /// The (first) attention marker (`*`), as in Figure 3.
    pub attention: Object,
    /// The second attention marker: a perceptual marker moved only by actions 14–19.
    pub second: Object,
}

impl ThreeBindings {
    /// Figure 3's two bindings (the second attention marker left out).
    pub fn figure3(&self) -> Bindings {
        Bindings {
            action: self.action,
            attention: self.attention,
        }
    }

    /// Figure 3's bindings with the second attention marker on `second`.
    pub fn with_second(bindings: Bindings, second: Object) -> Self {
        Self {
            action: bindings.action,
            attention: bindings.attention,
            second,
        }
    }
}

/// The 31-bit input vector of the three-marker system with its fields named. Bits 0–19 are
/// Figure 3's ([`Observation`]); bits 20–26 the second attention marker's local aspects, packed
/// as bits 4–10 pack the action marker's; bit 27 (28) the vertical (horizontal) alignment of the
/// second attention marker with the action marker; bit 29 (30) with the first attention marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct ThirdMarkerObservation {
    /// Figure 3's 20 bits.
    pub figure3: Observation,
    /// Local aspects at the second attention marker.
    pub second: MarkerAspects,
    /// Relational: the second attention marker and the action marker are vertically aligned.
    pub second_action_vertical: bool,
    /// Relational: the second attention marker and the action marker are horizontally aligned.
    pub second_action_horizontal: bool,
    /// Relational: the two attention markers are vertically aligned.
    pub second_attention_vertical: bool,
    /// Relational: the two attention markers are horizontally aligned.
    pub second_attention_horizontal: bool,
}

impl ThirdMarkerObservation {
    /// Number of bits in the input vector: 20 + 7 + 4.
    pub const BITS: u32 = 31;

    /// Packs the fields into the internal state (layout in the type's doc comment).
    pub fn encode(&self) -> InternalState {
        InternalState(
            self.figure3.encode().0
                | self.second.encode() << 20
                | (self.second_action_vertical as u32) << 27
                | (self.second_action_horizontal as u32) << 28
                | (self.second_attention_vertical as u32) << 29
                | (self.second_attention_horizontal as u32) << 30,
        )
    }

    /// Unpacks an internal state of the three-marker system (bit 31 is ignored).
    pub fn decode(state: InternalState) -> Self {
        let b = state.0;
        Self {
            figure3: Observation::decode(InternalState(b & ((1 << Observation::BITS) - 1))),
            second: MarkerAspects::decode(b >> 20 & 0x7f),
            second_action_vertical: b >> 27 & 1 == 1,
            second_action_horizontal: b >> 28 & 1 == 1,
            second_attention_vertical: b >> 29 & 1 == 1,
            second_attention_horizontal: b >> 30 & 1 == 1,
        }
    }
}

/// Names of the second attention marker's 6 perceptual actions, internal actions 14–19, in the
/// order of the first attention marker's (8–13).
const SECOND_NAMES: [&str; 6] = [
    "second-to-red",
    "second-to-green",
    "second-to-blue",
    "second-to-table",
    "second-to-top",
    "second-to-bottom",
];

/// The Figure 3 system with a second attention marker (docs/model.md section 3.7; Section 2.3).
///
/// Internal actions 0–13 are Figure 3's ([`Figure3Action`]); 14–19 move the second attention
/// marker as 8–13 move the first (to red, green, blue, the table, the top and the bottom of its
/// reference stack), with the same [`Figure3Config`] choices (scan order, color choice, held
/// block, [`StackReference`]). The bit-level choices of the config apply to the new marker's bits
/// too; an ablation ([`Figure3Config::ablate`]) acts on Figure 3's 20 bits only.
///
/// # Example
///
/// ```
/// use deictic_blocks::{Color, Scene};
/// use deictic_perception::third_marker::{ThirdMarker, ThirdMarkerObservation};
/// use deictic_perception::{Figure3, InternalAction, SensoryMotor};
///
/// let sm = ThirdMarker::default();
/// assert_eq!((sm.n_overt(), sm.n_perceptual()), (8, 12));
/// let scene: Scene = "gr b".parse().unwrap();
/// let start = sm.initial_config(&scene);
/// // Second attention marker to the green block (action 15): the first 20 bits are Figure 3's.
/// let looked = sm.configure(&scene, InternalAction(15), &start);
/// let state = sm.perceive(&scene, &looked);
/// assert_eq!(state.0 & 0xfffff, Figure3::default().perceive(&scene, &looked.figure3()).0);
/// let seen = ThirdMarkerObservation::decode(state);
/// assert_eq!(seen.second.color, Some(Color::Green));
/// assert!(seen.second_attention_vertical); // the first attention marker is on red, above green
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct ThirdMarker {
    /// The Figure 3 system it extends (its choices apply to the new marker too).
    pub figure3: Figure3,
}

impl ThirdMarker {
    /// Number of internal actions: Figure 3's 14 and the second attention marker's 6.
    pub const N_ACTIONS: usize = 20;

    /// The system with the given Figure 3 choices.
    pub fn new(config: Figure3Config) -> Self {
        Self {
            figure3: Figure3::new(config),
        }
    }

    /// `P(s, c)`: Figure 3's 20 bits for the first two markers ([`Figure3::bits`]), then the second
    /// attention marker's 7 local aspects and its 4 relational bits (Figure 3's relational rule,
    /// [`Figure3Config::relational`], applied to each pair).
    pub fn bits(&self, scene: &Scene, bindings: &ThreeBindings) -> InternalState {
        let c = &self.figure3.config;
        let first = self.figure3.bits(scene, &bindings.figure3()).0;
        let (_, pa) = marker_bits(scene, bindings.action, c);
        let (_, pt) = marker_bits(scene, bindings.attention, c);
        let (second, ps) = marker_bits(scene, bindings.second, c);
        let (va, ha) = relation(ps, pa, c.relational);
        let (vt, ht) = relation(ps, pt, c.relational);
        InternalState(
            first
                | second << 20
                | (va as u32) << 27
                | (ha as u32) << 28
                | (vt as u32) << 29
                | (ht as u32) << 30,
        )
    }

    /// The observation (fields named) of a scene under bindings.
    pub fn observation(&self, scene: &Scene, bindings: &ThreeBindings) -> ThirdMarkerObservation {
        ThirdMarkerObservation::decode(self.bits(scene, bindings))
    }

    /// Where the second attention marker goes for perceptual action `action` (14–19); `None` if
    /// the action is not one of them or fails (the binding then stays).
    fn move_second(
        &self,
        scene: &Scene,
        action: InternalAction,
        bindings: &ThreeBindings,
    ) -> Option<Object> {
        let k = action.index().checked_sub(14).filter(|&k| k < 6)?;
        // The first attention marker's action with the same target.
        let target = Figure3Action::ALL[8 + k].target()?;
        let reference = match self.figure3.config.attention_stack {
            StackReference::OwnStack => bindings.second,
            StackReference::ActionMarkerStack => bindings.action,
        };
        self.figure3
            .retarget(scene, target, bindings.second, reference)
    }
}

/// Every object a marker can be bound to in `scene`: the table, then each block in id order.
fn objects(scene: &Scene) -> impl Iterator<Item = Object> + Clone {
    std::iter::once(Object::Table)
        .chain((0..scene.n_blocks()).map(|b| Object::Block(BlockId(b as u16))))
}

impl SensoryMotor<Scene> for ThirdMarker {
    type Config = ThreeBindings;
    type External = PhysicalAction;

    fn n_overt(&self) -> usize {
        8
    }

    fn n_perceptual(&self) -> usize {
        12
    }

    fn action_name(&self, action: InternalAction) -> &'static str {
        match action.index() {
            i @ 14..=19 => SECOND_NAMES[i - 14],
            _ => self.figure3.action_name(action),
        }
    }

    /// Figure 3's start bindings ([`Figure3Config::start`]); the second attention marker starts
    /// where the first does.
    fn initial_config(&self, state: &Scene) -> ThreeBindings {
        let b = self.figure3.initial_config(state);
        ThreeBindings::with_second(b, b.attention)
    }

    /// [`ThirdMarker::bits`].
    fn perceive(&self, state: &Scene, config: &ThreeBindings) -> InternalState {
        self.bits(state, config)
    }

    /// Actions 0–13 as in Figure 3 (the second attention marker stays); 14–19 move only the
    /// second attention marker.
    fn configure(
        &self,
        state: &Scene,
        action: InternalAction,
        config: &ThreeBindings,
    ) -> ThreeBindings {
        if action.index() < 14 {
            let b = self.figure3.configure(state, action, &config.figure3());
            return ThreeBindings::with_second(b, config.second);
        }
        let mut next = *config;
        if let Some(o) = self.move_second(state, action, config) {
            next.second = o;
        }
        next
    }

    /// Figure 3's motor function: grasp and place at the action marker, everything else no-op.
    fn motor(&self, action: InternalAction, config: &ThreeBindings) -> PhysicalAction {
        self.figure3.motor(action, &config.figure3())
    }

    /// Every triple of objects, (n_blocks + 1)³ in all, in (action, attention, second) order.
    fn configurations(&self, state: &Scene) -> Vec<ThreeBindings> {
        let mut out = Vec::new();
        for action in objects(state) {
            for attention in objects(state) {
                for second in objects(state) {
                    out.push(ThreeBindings {
                        action,
                        attention,
                        second,
                    });
                }
            }
        }
        out
    }

    /// Perceptual actions move only the two attention markers: every pair of their bindings with
    /// `config`'s action marker.
    fn perceptual_configurations(
        &self,
        state: &Scene,
        config: &ThreeBindings,
    ) -> Vec<ThreeBindings> {
        let mut out = Vec::new();
        for attention in objects(state) {
            for second in objects(state) {
                out.push(ThreeBindings {
                    action: config.action,
                    attention,
                    second,
                });
            }
        }
        out
    }
}

/// The three-marker system seen from [`MarkedBlocks`](crate::marked::MarkedBlocks), as
/// [`AttentionView`](crate::marked::AttentionView) sees Figure 3: the action marker is part of the
/// world state, the configuration is the two attention markers (first, second), `P` is the 31-bit
/// input, and `M` is the identity on the 8 overt actions.
#[derive(Clone, Copy, Debug, Default)]
pub struct TwoAttentionView {
    /// The three-marker system.
    pub system: ThirdMarker,
}

impl TwoAttentionView {
    fn bindings(state: &MarkedScene, config: &(Object, Object)) -> ThreeBindings {
        ThreeBindings {
            action: state.action,
            attention: config.0,
            second: config.1,
        }
    }
}

impl SensoryMotor<MarkedScene> for TwoAttentionView {
    type Config = (Object, Object);
    type External = InternalAction;

    fn n_overt(&self) -> usize {
        8
    }

    fn n_perceptual(&self) -> usize {
        12
    }

    fn action_name(&self, action: InternalAction) -> &'static str {
        self.system.action_name(action)
    }

    /// Both attention markers on the table.
    fn initial_config(&self, _state: &MarkedScene) -> (Object, Object) {
        (Object::Table, Object::Table)
    }

    fn perceive(&self, state: &MarkedScene, config: &(Object, Object)) -> InternalState {
        self.system
            .perceive(&state.scene, &Self::bindings(state, config))
    }

    fn configure(
        &self,
        state: &MarkedScene,
        action: InternalAction,
        config: &(Object, Object),
    ) -> (Object, Object) {
        let next = self
            .system
            .configure(&state.scene, action, &Self::bindings(state, config));
        (next.attention, next.second)
    }

    fn motor(&self, action: InternalAction, _config: &(Object, Object)) -> InternalAction {
        action
    }

    /// Every pair of attention-marker bindings, (n_blocks + 1)² in all.
    fn configurations(&self, state: &MarkedScene) -> Vec<(Object, Object)> {
        let objs: Vec<Object> = objects(&state.scene).collect();
        objs.iter()
            .flat_map(|&a| objs.iter().map(move |&b| (a, b)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{check_embodied, CheckOptions};
    use crate::env::Embodied;
    use deictic_blocks::{BlocksTask, Color};

    const B: fn(u16) -> Object = |i| Object::Block(BlockId(i));
    const T: Object = Object::Table;

    fn on(action: Object, attention: Object, second: Object) -> ThreeBindings {
        ThreeBindings {
            action,
            attention,
            second,
        }
    }

    /// "rg b": stack 0 is red block 0 (bottom) under green block 1; stack 1 is blue block 2.
    fn rg_b() -> Scene {
        "rg b".parse().unwrap()
    }

    #[test]
    fn the_31_bits_of_a_two_stack_pile_worked_out_by_hand() {
        // Action on r (0), attention on b (2), second attention marker on g (1).
        let s = ThirdMarker::default().bits(&rg_b(), &on(B(0), B(2), B(1)));
        // Peripheral: red, green, blue in the scene, hand empty: 1 + 2 + 4 = 7.
        // Action marker on r: red 1, block 4, one block above 8, on the table 32 = 45, << 4.
        // Attention marker on b: blue 3, block 4, none above, on the table 32 = 39, << 11.
        // Figure 3's relational: stacks 0 and 1, not vertical; both at height 0: horizontal 1 << 19.
        // Second marker on g: green 2, block 4, none above, not on the table = 6, << 20.
        // Second vs action: same stack (vertical, 1 << 27), heights 1 and 0 (not horizontal).
        // Second vs attention: other stack, other height: 0, 0.
        let expected = 7 + (45 << 4) + (39 << 11) + (1 << 19) + (6 << 20) + (1 << 27);
        assert_eq!(s.0, expected);
        assert_eq!(expected, 141_114_071);
    }

    #[test]
    fn the_bits_with_a_held_block_worked_out_by_hand() {
        let mut scene = rg_b();
        assert!(scene.grasp(B(1)));
        // Now "r b" with g held; the blue block is stack 1, height 0.
        let sm = ThirdMarker::default();
        // Action on b, attention on the table, second on the held g.
        let s = sm.bits(&scene, &on(B(2), T, B(1)));
        // Peripheral 1 + 2 + 4 + 8 (hand) = 15; action on b: 3 + 4 + 32 = 39, << 4; attention on
        // the table: 0; Figure 3's relational 0, 0 (a marker on the table). Second on the held g:
        // green 2, block 4, held 64 = 70, << 20; aligned with nothing (held vs placed, held vs
        // table).
        assert_eq!(s.0, 15 + (39 << 4) + (70 << 20));
        // Both attention markers on the held block: vertically aligned, not horizontally (the
        // Figure 3 rule for two markers on the held block).
        let s = sm.bits(&scene, &on(B(2), B(1), B(1)));
        assert_eq!(s.0, 15 + (39 << 4) + (70 << 11) + (70 << 20) + (1 << 29));
        let o = ThirdMarkerObservation::decode(s);
        assert!(o.second_attention_vertical && !o.second_attention_horizontal);
        assert!(o.second.held && o.figure3.attention.held);
        assert_eq!(o.encode(), s);
    }

    #[test]
    fn the_same_block_is_aligned_both_ways_and_the_table_never() {
        let sm = ThirdMarker::default();
        let o = sm.observation(&rg_b(), &on(B(1), T, B(1)));
        assert!(o.second_action_vertical && o.second_action_horizontal);
        assert!(!o.second_attention_vertical && !o.second_attention_horizontal);
        let o = sm.observation(&rg_b(), &on(T, T, T));
        assert_eq!(
            sm.bits(&rg_b(), &on(T, T, T)).0,
            7,
            "only the peripheral bits"
        );
        assert_eq!(o.second, MarkerAspects::default());
    }

    #[test]
    fn the_first_20_bits_are_figure3s_in_every_configuration() {
        let mut scene: Scene = "rgb gr b".parse().unwrap();
        let configs = [
            Figure3Config::default(),
            Figure3Config {
                held_in_scene: false,
                height: crate::HeightAspect::StackSize,
                table_aspects: crate::TableAspects::StacksOnIt,
                relational: crate::RelationalRule::SameObject,
                ..Figure3Config::default()
            },
        ];
        let mut checked = 0;
        for grasp in [None, Some(B(5))] {
            if let Some(o) = grasp {
                assert!(scene.grasp(o));
            }
            for config in configs {
                let sm = ThirdMarker::new(config);
                for b in sm.configurations(&scene) {
                    let bits = sm.perceive(&scene, &b).0;
                    assert_eq!(bits >> ThirdMarkerObservation::BITS, 0);
                    let f3 = sm.figure3.perceive(&scene, &b.figure3()).0;
                    assert_eq!(bits & ((1 << 20) - 1), f3, "{b:?}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 2 * 2 * 7 * 7 * 7);
    }

    #[test]
    fn the_new_bits_are_figure3s_local_and_relational_bits_for_the_swapped_marker() {
        // The second attention marker's 7 bits and its alignment with the action marker are what
        // Figure 3 reports for an attention marker bound where the second one is.
        let mut scene: Scene = "rgb gr b".parse().unwrap();
        let sm = ThirdMarker::default();
        for held in [false, true] {
            if held {
                assert!(scene.grasp(B(5)));
            }
            for b in sm.configurations(&scene) {
                let o = sm.observation(&scene, &b);
                let with_action = Figure3::observe(&scene, &on(b.action, b.second, T).figure3());
                assert_eq!(o.second, with_action.attention);
                assert_eq!(o.second_action_vertical, with_action.vertically_aligned);
                assert_eq!(o.second_action_horizontal, with_action.horizontally_aligned);
                let with_first = Figure3::observe(&scene, &on(b.attention, b.second, T).figure3());
                assert_eq!(o.second_attention_vertical, with_first.vertically_aligned);
                assert_eq!(
                    o.second_attention_horizontal,
                    with_first.horizontally_aligned
                );
            }
        }
    }

    #[test]
    fn the_new_perceptual_actions_move_only_the_new_marker() {
        let scene: Scene = "rgb gr b".parse().unwrap();
        let sm = ThirdMarker::default();
        for b in sm.configurations(&scene) {
            for a in 0..ThirdMarker::N_ACTIONS as u8 {
                let next = sm.configure(&scene, InternalAction(a), &b);
                if a >= 14 {
                    assert_eq!(next.figure3(), b.figure3(), "action {a} from {b:?}");
                } else {
                    assert_eq!(next.second, b.second, "action {a} from {b:?}");
                    let f3 = sm
                        .figure3
                        .configure(&scene, InternalAction(a), &b.figure3());
                    assert_eq!(next.figure3(), f3);
                }
            }
        }
        // And they move it as the first attention marker's actions move that one.
        for b in sm.configurations(&scene) {
            for k in 0..6u8 {
                let moved = sm.configure(&scene, InternalAction(14 + k), &b).second;
                let first = sm
                    .figure3
                    .configure(
                        &scene,
                        InternalAction(8 + k),
                        &on(b.action, b.second, T).figure3(),
                    )
                    .attention;
                assert_eq!(moved, first, "action {} from {b:?}", 14 + k);
            }
        }
    }

    #[test]
    fn the_new_perceptual_actions_on_a_small_pile_worked_out_by_hand() {
        let sm = ThirdMarker::default();
        let scene = rg_b();
        let from = |second| on(T, T, second);
        let go = |a: u8, second| {
            sm.configure(&scene, InternalAction(a), &from(second))
                .second
        };
        assert_eq!(go(14, T), B(0), "to red");
        assert_eq!(go(15, T), B(1), "to green");
        assert_eq!(go(16, B(0)), B(2), "to blue");
        assert_eq!(go(17, B(2)), T, "to table");
        assert_eq!(go(18, B(0)), B(1), "to the top of its stack");
        assert_eq!(go(19, B(1)), B(0), "to the bottom of its stack");
        assert_eq!(go(19, T), T, "from the table the stack actions fail");
        assert_eq!(go(18, B(2)), B(2), "already at the top");
        // With the action marker's stack as reference, the stack actions follow the action marker.
        let sm = ThirdMarker::new(Figure3Config {
            attention_stack: StackReference::ActionMarkerStack,
            ..Figure3Config::default()
        });
        let next = sm.configure(&scene, InternalAction(18), &on(B(0), T, B(2)));
        assert_eq!(next.second, B(1));
        let names: Vec<&str> = (14..20)
            .map(|a| sm.action_name(InternalAction(a)))
            .collect();
        assert_eq!(names, SECOND_NAMES);
        assert_eq!(sm.action_name(InternalAction(13)), "attention-to-bottom");
    }

    #[test]
    fn the_second_attention_marker_starts_with_the_first() {
        let scene = rg_b();
        for start in crate::StartBindings::ALL {
            let sm = ThirdMarker::new(Figure3Config {
                start,
                ..Figure3Config::default()
            });
            let b = sm.initial_config(&scene);
            assert_eq!(b.figure3(), sm.figure3.initial_config(&scene));
            assert_eq!(b.second, b.attention);
        }
        assert_eq!(
            ThirdMarker::default().initial_config(&scene),
            on(B(1), B(1), B(1))
        );
    }

    #[test]
    fn the_three_marker_system_passes_the_conformance_checker() {
        let env = Embodied::new(
            BlocksTask::default(),
            ThirdMarker::default(),
            "gr b".parse().unwrap(),
        );
        let report = check_embodied(&env, &CheckOptions::default()).unwrap();
        assert_eq!(report.trials, 17);
        assert!(report.overt_executed > 0 && report.perceptual_executed > 0);
    }

    #[test]
    fn the_view_of_marked_blocks_is_the_system_with_the_action_marker_from_the_world() {
        let scene = rg_b();
        let state = MarkedScene::new(&scene, B(0));
        let view = TwoAttentionView::default();
        assert_eq!(view.configurations(&state).len(), 16);
        for c in view.configurations(&state) {
            let b = on(B(0), c.0, c.1);
            assert_eq!(view.perceive(&state, &c), view.system.perceive(&scene, &b));
            for a in 8..20u8 {
                let next = view.configure(&state, InternalAction(a), &c);
                let full = view.system.configure(&scene, InternalAction(a), &b);
                assert_eq!(next, (full.attention, full.second));
            }
        }
        assert_eq!(Color::Green, scene.color(BlockId(1)));
    }
}
