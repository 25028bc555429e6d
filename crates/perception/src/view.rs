//! Text views of a marked scene (for `deictic show`, traces and text renders): a pile drawn with
//! its markers (`+` action, `*` attention), the 20 bits of Figure 3 decoded, and a plan step by
//! step.

use crate::{Bindings, Figure3, MarkerAspects, Observation};
use deictic_blocks::{Color, Object, Scene};
use std::fmt::Write;

fn marks(bindings: &Bindings, object: Object) -> String {
    let mut s = String::new();
    if bindings.action == object {
        s.push('+');
    }
    if bindings.attention == object {
        s.push('*');
    }
    s
}

/// Draws a scene: stacks as columns (bottom on the table line), the hand above, markers beside
/// the objects they are bound to.
pub fn draw_scene(scene: &Scene, bindings: &Bindings) -> String {
    const WIDTH: usize = 4;
    let mut out = String::new();
    match scene.held() {
        Some(h) => {
            let _ = writeln!(
                out,
                "hand: {}{}",
                scene.color(h).letter(),
                marks(bindings, Object::Block(h))
            );
        }
        None => out.push_str("hand: (empty)\n"),
    }
    let height = scene.stacks().iter().map(Vec::len).max().unwrap_or(0);
    for row in (0..height).rev() {
        let mut line = String::new();
        for stack in scene.stacks() {
            let cell = match stack.get(row) {
                Some(&b) => format!(
                    "{}{}",
                    scene.color(b).letter(),
                    marks(bindings, Object::Block(b))
                ),
                None => String::new(),
            };
            let _ = write!(line, "{cell:<WIDTH$}");
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    let width = (scene.stacks().len() * WIDTH).max(WIDTH);
    let _ = writeln!(
        out,
        "{} table{}",
        "=".repeat(width),
        marks(bindings, Object::Table)
    );
    out
}

fn color_name(c: Option<Color>) -> &'static str {
    match c {
        None => "none",
        Some(Color::Red) => "red",
        Some(Color::Green) => "green",
        Some(Color::Blue) => "blue",
    }
}

fn describe_marker(name: &str, m: &MarkerAspects) -> String {
    let above = if m.blocks_above >= 3 {
        "3+".to_string()
    } else {
        m.blocks_above.to_string()
    };
    format!(
        "{name:<9} color={} shape={} blocks_above={} on_table={} held={}",
        color_name(m.color),
        if m.is_block { "block" } else { "table" },
        above,
        m.on_table as u8,
        m.held as u8
    )
}

/// The 20 bits of the Figure 3 input vector, then each field decoded.
pub fn describe_observation(obs: &Observation) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "bits (0..19, peripheral|action|attention|relational): {}",
        obs.bit_string()
    );
    let _ = writeln!(out, "internal_state={}", obs.encode().0);
    let _ = writeln!(
        out,
        "peripheral red_in_scene={} green_in_scene={} blue_in_scene={} object_in_hand={}",
        obs.red_in_scene as u8,
        obs.green_in_scene as u8,
        obs.blue_in_scene as u8,
        obs.object_in_hand as u8
    );
    let _ = writeln!(out, "{}", describe_marker("action", &obs.action));
    let _ = writeln!(out, "{}", describe_marker("attention", &obs.attention));
    let _ = writeln!(
        out,
        "relational vertically_aligned={} horizontally_aligned={}",
        obs.vertically_aligned as u8, obs.horizontally_aligned as u8
    );
    out
}

/// A scene drawn and its observation decoded, as `deictic show` prints it.
pub fn show(scene: &Scene, bindings: &Bindings) -> String {
    let obs = Figure3::observe(scene, bindings);
    format!(
        "{}{}",
        draw_scene(scene, bindings),
        describe_observation(&obs)
    )
}
