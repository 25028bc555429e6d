"""Drives the trace viewer (`deictic trace NAME --html FILE`) in headless Chromium through Selenium.

Opens the page from a file:// URL, steps through every event with the keyboard (and checks the
buttons, the slider by script and by its arrow keys, Home/End and play/pause), and at every step
checks that what is drawn and shown matches the trace data embedded in the page: each marker's
bound object and its position over that object, the pile's blocks, the 20 bits and every decoded
field of the input vector (Figure 3), and the event's action, lion, error and suppression. That
data is written from the same trace as the text of `deictic trace` (crates/cli/tests/
trace_html.rs checks that both have the same events in the same order); this test checks the
drawing against the data, not the data itself. Saves screenshots (PNG) to the output folder. Exits non-zero on the first mismatch.

Usage: check_viewer.py PAGE.html OUT_DIR [--chromium PATH] [--chromedriver PATH]
"""

import argparse
import json
import pathlib
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys


class Mismatch(Exception):
    """What the page shows differs from the trace's data."""


def expect(ok, what):
    if not ok:
        raise Mismatch(what)


def embedded_trace(html):
    """The JSON the page carries, read from the file (not from the page's own script)."""
    start = html.index("/*TRACE*/") + len("/*TRACE*/")
    end = html.index(";/*END*/", start)
    return json.loads(html[start:end])


def yes(v):
    return "yes" if v else "no"


# Reads in one round trip what the page shows: the drawn blocks and markers with their boxes on
# screen, the captions, the 20 bit cells, the decoded fields and the event card's key items.
SNAPSHOT = """
const box = (el) => { const r = el.getBoundingClientRect(); return {x: r.x, y: r.y, w: r.width, h: r.height}; };
const q = (sel, root) => (root || document).querySelector(sel);
const text = (sel, root) => { const el = q(sel, root); return el ? el.textContent : null; };
const card = q('#event');
return {
  index: document.body.dataset.index,
  position: text('#position'),
  blocks: [...document.querySelectorAll('#scene rect.block')].map((r) => ({
    object: r.dataset.object, color: r.dataset.color, stack: r.dataset.stack || null,
    height: r.dataset.height || null, held: r.dataset.held || null, box: box(r)})),
  objects: Object.fromEntries([...document.querySelectorAll('#scene rect[data-object]')].map(
    (r) => [r.dataset.object, box(r)])),
  markers: Object.fromEntries(['action', 'attention'].map((k) => {
    const g = q('#marker-' + k);
    return [k, g && {object: g.dataset.object, outline: box(g.querySelector('rect')),
                     caption: text('[data-role="' + k + '-object"]')}];
  })),
  bits: [...document.querySelectorAll('#bits .bit')].map((c) => [+c.dataset.bit, c.classList.contains('on')]),
  bitsState: text('#bits-state'),
  fields: Object.fromEntries([...document.querySelectorAll('#decode td[data-field]')].map(
    (td) => [td.dataset.field, td.textContent])),
  fieldLabels: Object.fromEntries([...document.querySelectorAll('#decode td[data-field]')].map((td) => {
    let l = td.previousElementSibling;
    while (l && l.dataset.field) l = l.previousElementSibling;
    return [td.dataset.field, l ? l.textContent : null];
  })),
  action: text('[data-role="action"]', card),
  to: text('[data-role="to"]', card),
  lion: text('[data-role="lion"]', card),
  error: text('[data-role="error"]', card),
  suppressed: !!q('[data-role="suppressed"]', card),
  note: text('.note', card),
  filmCurrent: (() => { const t = q('#film .thumb.current'), f = q('#film');
    if (!t) return null;
    const a = t.getBoundingClientRect(), b = f.getBoundingClientRect();
    return {left: a.left - b.left, right: a.right - b.left, width: f.clientWidth}; })(),
  tickCurrent: (() => { const t = q('#timeline .tick.current'), f = q('#timeline');
    if (!t) return null;
    const a = t.getBoundingClientRect(), b = f.getBoundingClientRect();
    return {top: a.top - b.top, bottom: a.bottom - b.top, height: f.clientHeight}; })(),
  views: [...card.querySelectorAll('tr[data-view]')].map((r) => +r.dataset.view),
  labels: [...card.querySelectorAll('.kv [data-label]')].map((p) => p.dataset.label),
};
"""


# The words beside each decoded field (Figure 3's aspects, docs/model.md section 3.1).
FIELD_LABELS = {
    **{f"{m}.{f}": f.replace("_", " ") for m in ("action", "attention")
       for f in ("color", "shape", "blocks_above", "on_table", "held")},
    "vertically_aligned": "same stack", "horizontally_aligned": "same height",
    "red_in_scene": "red in scene", "green_in_scene": "green in scene",
    "blue_in_scene": "blue in scene", "object_in_hand": "object in hand",
}


def check_step(driver, trace, i):
    """Checks the page at event i against the trace's data."""
    page = driver.execute_script(SNAPSHOT)
    event = trace["events"][i]
    frame = trace["frames"][event["frame"]]
    state = trace["states"][str(frame["state"])]
    expect(page["index"] == str(i), f"event {i}: the page is at event {page['index']}")
    expect(page["position"] == f"event {i + 1} / {len(trace['events'])}",
           f"event {i}: position reads {page['position']!r}")

    # The pile: every block drawn once, in its stack and at its height, with its color.
    drawn = {b["object"]: b for b in page["blocks"]}
    expect(len(drawn) == len(page["blocks"]), f"event {i}: a block is drawn twice")
    want = {}
    for s, stack in enumerate(frame["stacks"]):
        for h, b in enumerate(stack):
            want[f"b{b['id']}"] = (b["color"], str(s), str(h), None)
    if frame["held"]:
        want[f"b{frame['held']['id']}"] = (frame["held"]["color"], None, None, "1")
    expect(set(drawn) == set(want), f"event {i}: blocks drawn {sorted(drawn)}, want {sorted(want)}")
    for obj, w in want.items():
        b = drawn[obj]
        got = (b["color"], b["stack"], b["height"], b["held"])
        expect(got == w, f"event {i}: block {obj} drawn as {got}, want {w}")
    # Stacks are drawn left to right, each bottom up, blocks on top of each other.
    for s, stack in enumerate(frame["stacks"]):
        ys = [drawn[f"b{b['id']}"]["box"]["y"] for b in stack]
        expect(ys == sorted(ys, reverse=True) and len(set(ys)) == len(ys),
               f"event {i}: stack {s} is not drawn bottom up")
    xs = [drawn[f"b{stack[0]['id']}"]["box"]["x"] for stack in frame["stacks"]]
    expect(xs == sorted(xs) and len(set(xs)) == len(xs), f"event {i}: stacks are not drawn left to right")

    # Both markers: bound to the frame's objects, and drawn over them.
    for kind in ("action", "attention"):
        m = page["markers"][kind]
        expect(m is not None, f"event {i}: no {kind} marker drawn")
        obj = m["object"]
        expect(obj == frame[kind], f"event {i}: the {kind} marker is on {obj}, the trace says {frame[kind]}")
        target = page["objects"].get(obj)
        expect(target is not None, f"event {i}: the {kind} marker's object {obj} is not drawn")
        # The marker's outline is centred on its object (on the table: over its surface).
        o = m["outline"]
        cx, cy = o["x"] + o["w"] / 2, o["y"] + o["h"] / 2
        expect(target["x"] <= cx <= target["x"] + target["w"],
               f"event {i}: the {kind} marker is drawn at x={cx:.0f}, off its object {obj}")
        tcy = target["y"] + target["h"] / 2
        expect(abs(cy - tcy) < (4 if obj != "table" else 12),
               f"event {i}: the {kind} marker is drawn at y={cy:.0f}, off its object {obj} (y={tcy:.0f})")
        expect(m["caption"] == frame[kind], f"event {i}: the caption says {kind} on {m['caption']!r}")

    # The 20 bits and their reading.
    bits = state["bits"].replace(" ", "")
    expect(sorted(n for n, _ in page["bits"]) == list(range(20)), f"event {i}: bits shown {page['bits']}")
    for n, on in page["bits"]:
        expect(on == (bits[n] == "1"), f"event {i}: bit {n} shown {'on' if on else 'off'}, the state has {bits[n]}")
    expect(f"#{frame['state']} " in page["bitsState"],
           f"event {i}: the bits are titled {page['bitsState']!r}, not internal state {frame['state']}")
    # The world at the goal is the end of the trial: no consistency label there.
    at_goal = (trace["solved"] and event["frame"] == len(trace["frames"]) - 1
               and event["kind"] != "perceptual")
    expect(("goal reached" in page["bitsState"]) == at_goal,
           f"event {i}: the bits are titled {page['bitsState']!r} (at the goal: {at_goal})")
    # The step of the event (an update's own decision) is highlighted and in the strip's view.
    fc = page["filmCurrent"]
    if fc is not None:
        expect(fc["left"] >= -1 and fc["right"] <= fc["width"] + 1,
               f"event {i}: the current thumbnail is out of the filmstrip's view: {fc}")
    tc = page["tickCurrent"]
    expect(tc is not None and tc["top"] >= -3 and tc["bottom"] <= tc["height"] + 3,
           f"event {i}: the current tick is out of the timeline's view: {tc}")
    fields = {}
    for m in ("action", "attention"):
        for f in ("color", "shape", "blocks_above"):
            fields[f"{m}.{f}"] = state[m][f]
        for f in ("on_table", "held"):
            fields[f"{m}.{f}"] = yes(state[m][f])
    for f in ("vertically_aligned", "horizontally_aligned", "red_in_scene", "green_in_scene",
              "blue_in_scene", "object_in_hand"):
        fields[f] = yes(state[f])
    expect(page["fields"] == fields, f"event {i}: decoded fields shown {page['fields']}, want {fields}")
    expect(page["fieldLabels"] == FIELD_LABELS,
           f"event {i}: fields labelled {page['fieldLabels']}, want {FIELD_LABELS}")
    # Cross-check with the picture (the default Figure 3 readings): the color each marker reports
    # is the color of the block it is drawn on, and the hand bit says whether a block is held.
    for m in ("action", "attention"):
        obj = frame[m]
        color = "none" if obj == "table" else drawn[obj]["color"]
        expect(page["fields"][f"{m}.color"] == color,
               f"event {i}: {m} color shown {page['fields'][m + '.color']}, drawn on {color}")
    expect(page["fields"]["object_in_hand"] == yes(frame["held"]), f"event {i}: object in hand shown wrong")

    # The event itself.
    actions = trace["actions"]
    if event["kind"] == "perceptual":
        expect(page["action"] == actions[event["action"]], f"event {i}: the look shown is {page['action']!r}")
        expect((page["to"] or "").startswith(f"#{event['to']} "), f"event {i}: the view produced shown {page['to']!r}")
    elif event["kind"] == "overt":
        expect(page["views"] == [v["state"] for v in event["views"]], f"event {i}: views shown {page['views']}")
        lion = event["lion"]
        expect(page["action"] == actions[lion["action"]], f"event {i}: the action shown is {page['action']!r}")
        expect(page["lion"] == f"(#{lion['state']}, {actions[lion['action']]})",
               f"event {i}: the lion shown is {page['lion']!r}, the trace has {lion}")
        want_labels = [{True: "consistent", False: "inconsistent", None: "unlabelled"}[d["consistent"]]
                       for d in (event["policy"], lion)]
        expect(page["labels"] == want_labels, f"event {i}: decision labels shown {page['labels']}, want {want_labels}")
    else:
        d = event["decision"]
        expect(page["lion"] == f"(#{d['state']}, {actions[d['action']]})",
               f"event {i}: the updated decision shown is {page['lion']!r}, the trace has {d}")
        expect(page["suppressed"] == event["suppressed"], f"event {i}: suppression shown wrong")
        if event["suppressed"]:
            expect(page["note"] == trace["suppression"],
                   f"event {i}: the note says {page['note']!r}, not the learner's rule")
        expect(abs(float(page["error"]) - event["error"]) <= 0.05 + 1e-9,
               f"event {i}: error shown {page['error']}, the trace has {event['error']}")
        want_label = {True: "consistent", False: "inconsistent", None: "unlabelled"}[d["consistent"]]
        expect(page["labels"] == [want_label], f"event {i}: label shown {page['labels']}, want {want_label}")
    return page


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("page")
    p.add_argument("out")
    p.add_argument("--long", help="a page of a long trial: only the scrolling of its timeline and "
                   "filmstrip is checked, at its first, middle and last events")
    p.add_argument("--chromium", default="/usr/bin/chromium")
    p.add_argument("--chromedriver", default="/usr/bin/chromedriver")
    a = p.parse_args()
    page = pathlib.Path(a.page).resolve()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    trace = embedded_trace(page.read_text(encoding="utf-8"))
    n = len(trace["events"])
    expect(n > 0, "the trace has no events")

    options = webdriver.ChromeOptions()
    options.binary_location = a.chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--window-size=1440,1280", "--force-device-scale-factor=1"):
        options.add_argument(flag)
    started = time.monotonic()
    driver = webdriver.Chrome(service=Service(executable_path=a.chromedriver), options=options)
    try:
        driver.get(page.as_uri())
        errors = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
        expect(not errors, f"the page logged errors: {errors}")
        expect(driver.execute_script("return window.viewer && window.viewer.count") == n,
               "the page does not see every event")
        body = driver.find_element(By.TAG_NAME, "body")
        # Every event, forward with the right arrow key.
        for i in range(n):
            if i > 0:
                body.send_keys(Keys.ARROW_RIGHT)
            check_step(driver, trace, i)
            if i == min(n - 1, 12):
                driver.save_screenshot(str(out / "viewer-step.png"))
        body.send_keys(Keys.ARROW_RIGHT)
        check_step(driver, trace, n - 1)  # stays at the last event
        # Back with the left arrow key, a few steps.
        for i in range(n - 2, max(-1, n - 6), -1):
            body.send_keys(Keys.ARROW_LEFT)
            check_step(driver, trace, i)
        # Home, End, the buttons and the slider.
        body.send_keys(Keys.END)
        check_step(driver, trace, n - 1)
        body.send_keys(Keys.HOME)
        check_step(driver, trace, 0)
        driver.find_element(By.ID, "next").click()
        check_step(driver, trace, 1)
        driver.find_element(By.ID, "prev").click()
        check_step(driver, trace, 0)
        driver.find_element(By.ID, "last").click()
        check_step(driver, trace, n - 1)
        driver.find_element(By.ID, "first").click()
        check_step(driver, trace, 0)
        middle = n // 2
        driver.execute_script(
            "const s = document.getElementById('slider'); s.value = arguments[0];"
            "s.dispatchEvent(new Event('input'));", middle)
        check_step(driver, trace, middle)
        # The slider as a user moves it: focused, then the arrow keys (the browser steps it).
        slider = driver.find_element(By.ID, "slider")
        slider.send_keys(Keys.ARROW_RIGHT)
        check_step(driver, trace, middle + 1)
        slider.send_keys(Keys.ARROW_LEFT, Keys.ARROW_LEFT)
        check_step(driver, trace, middle - 1)
        # Play (the space key) steps on by itself, one event per 0.7 s; space again pauses.
        body.send_keys(Keys.HOME)
        body.send_keys(" ")
        time.sleep(1.6)
        body.send_keys(" ")
        played = driver.execute_script("return window.viewer.index()")
        expect(played >= 1, f"play did not step on: still at event {played}")
        time.sleep(0.9)
        expect(driver.execute_script("return window.viewer.index()") == played,
               "the second space did not pause")
        check_step(driver, trace, played)
        # A timeline tick jumps too.
        driver.find_element(By.CSS_SELECTOR, f'#timeline .tick[data-i="{n - 3}"]').click()
        check_step(driver, trace, n - 3)
        # The screenshot of the issue: an overt decision, with the pile, both markers and S_t.
        overt = [i for i, e in enumerate(trace["events"]) if e["kind"] == "overt"]
        shot = max((i for i in overt if len(trace["events"][i]["views"]) > 1), default=overt[-1])
        driver.execute_script("window.viewer.go(arguments[0])", shot)
        check_step(driver, trace, shot)
        driver.save_screenshot(str(out / "viewer.png"))
        # A narrow window stacks the two columns and keeps the page as wide as the window (the
        # filmstrip scrolls inside its card).
        driver.set_window_size(900, 1000)
        wide = driver.execute_script(
            "return [document.documentElement.scrollWidth, document.documentElement.clientWidth]")
        expect(wide[0] <= wide[1] + 1, f"a 900-px window: the page is {wide[0]} px wide for {wide[1]}")
        errors = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
        expect(not errors, f"the page logged errors: {errors}")
        if a.long:
            long_page = pathlib.Path(a.long).resolve()
            long_trace = embedded_trace(long_page.read_text(encoding="utf-8"))
            driver.set_window_size(1440, 1280)
            driver.get(long_page.as_uri())
            m = len(long_trace["events"])
            rows = driver.execute_script(
                "const t = document.getElementById('timeline'); return [t.scrollHeight, t.clientHeight]")
            expect(rows[0] > rows[1], f"the long page's {m} events fit the timeline ({rows}): not a long trial")
            for i in (m - 1, m // 2, 0):
                driver.execute_script("window.viewer.go(arguments[0])", i)
                check_step(driver, long_trace, i)
            errors = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
            expect(not errors, f"the long page logged errors: {errors}")
    finally:
        driver.quit()
    print(f"browser test OK: {n} events checked in {time.monotonic() - started:.1f} s; "
          f"screenshots {out / 'viewer.png'}, {out / 'viewer-step.png'}")


if __name__ == "__main__":
    try:
        main()
    except Mismatch as e:
        print(f"browser test FAILED: {e}", file=sys.stderr)
        sys.exit(1)
