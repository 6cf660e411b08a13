"""The inspector's page in a real headless Chromium (Playwright's sync API).

Select them with ``-m browser`` (or leave them out with ``-m "not browser"``). They need
Debian's Chromium at /usr/bin/chromium; Playwright never downloads a browser here. With
PROFETA_SCREENSHOTS=DIR the forklift test saves full-page screenshots in DIR.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

if os.environ.get("CI") == "true":  # CI installs the extras and Chromium (.ci/run): there they must run
    import playwright.sync_api as sync_api  # noqa: F401
    import starlette  # noqa: F401
    import uvicorn  # noqa: F401
else:
    pytest.importorskip("starlette")
    pytest.importorskip("uvicorn")
    sync_api = pytest.importorskip("playwright.sync_api")

from profeta_lang.inspect import Inspector, inspect_recording  # noqa: E402
from profeta_lang.inspect.server import serve  # noqa: E402
from profeta_lang.launch import build_engine  # noqa: E402
from profeta_lang.pfa import load_program  # noqa: E402

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
FORKLIFT = ROOT / "programs" / "forklift.pfa"
CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
WAIT = 20_000  # ms: what a slow machine may need, never what the test expects


@pytest.fixture(scope="module")
def chromium():
    if not CHROMIUM.exists():
        if os.environ.get("CI") == "true":
            pytest.fail("CI must run the browser tests: no Chromium at /usr/bin/chromium (apt-get install chromium)")
        pytest.skip("the browser tests need Chromium, no Chromium at /usr/bin/chromium: apt-get install chromium")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        yield browser
        browser.close()


@pytest.fixture
def open_page(chromium):
    """open_page(inspector) -> a page showing it; errors in the page's script fail the test."""
    opened = []

    def open_(inspector):
        served = serve(inspector, port=0)
        page = chromium.new_page(viewport={"width": 1400, "height": 900})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        opened.append((served, page, errors))
        page.goto(served.url)
        return page

    yield open_
    for served, page, errors in opened:
        page.close()
        served.close()
        assert not errors, errors


def _shot(page, name: str) -> None:
    folder = os.environ.get("PROFETA_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        page.evaluate("window.scrollTo(0, 0)")  # clicks scrolled it: the sticky bar would float mid-page
        page.screenshot(path=str(Path(folder) / name), full_page=True)


def _stage(page) -> str:
    return page.text_content("[data-testid=agent-forklift] [data-testid=agent-stage]")


def _fresh_warehouse() -> None:
    # the forklift's simulated world lives in its module: a forklift run earlier in this
    # process (another test) left it with every pallet delivered
    warehouse = sys.modules.get("warehouse")
    if warehouse is not None:
        warehouse.reset_world()


def test_the_page_follows_pauses_steps_and_commands_a_running_forklift(open_page):
    program = load_program(str(FORKLIFT))
    _fresh_warehouse()
    engine = build_engine(program, name="forklift")
    inspector = Inspector(engine, programs={"forklift": str(FORKLIFT)}, speed=10)
    inspector.start()
    try:
        page = open_page(inspector)
        expect = sync_api.expect
        expect(page.locator("[data-testid=agent-forklift]")).to_be_visible(timeout=WAIT)
        page.wait_for_function("document.querySelectorAll('[data-testid=group]').length > 0", timeout=WAIT)
        first_stage = _stage(page)
        first_names = page.eval_on_selector_all("[data-testid=group]", "gs => gs.map(g => g.dataset.name)")
        # the run moves on: another stage, and a belief it had not at first
        page.wait_for_function(
            "s => document.querySelector('[data-testid=agent-forklift] [data-testid=agent-stage]').textContent !== s",
            arg=first_stage, timeout=WAIT)
        page.wait_for_function(
            "names => [...document.querySelectorAll('[data-testid=group]')].some(g => !names.includes(g.dataset.name))",
            arg=first_names, timeout=WAIT)
        # the diagram lights the stage the agent is in
        page.wait_for_function(
            "() => { const n = document.querySelector('[data-testid=stage-node].current');"
            " return n && n.dataset.stage === document.querySelector('[data-testid=agent-stage]').textContent; }",
            timeout=WAIT)
        _shot(page, "inspector-live.png")

        page.click("#pause")
        expect(page.locator("#status")).to_have_attribute("data-state", "paused", timeout=WAIT)
        # the page shows the paused run's cycle once its last push came (a fixed 300 ms wait was too short under load)
        deadline = time.monotonic() + WAIT / 1000
        while True:
            before = inspector.overview()["agents"][0]["cycle"]
            if page.text_content("[data-testid=agent-cycle]") == str(before) or time.monotonic() > deadline:
                break
            page.wait_for_timeout(50)
        assert int(page.text_content("[data-testid=agent-cycle]")) == before
        page.click("#step")
        expect(page.locator("[data-testid=agent-cycle]")).to_have_text(str(before + 1), timeout=WAIT)
        expect(page.locator("#status")).to_have_attribute("data-state", "paused")

        # a bad line: the REPL's message, verbatim, with its caret
        page.fill("#command", "+pose(1,")
        page.press("#command", "Enter")
        expect(page.locator("#command-error")).to_be_visible(timeout=WAIT)
        error = page.text_content("#command-error")
        assert error.startswith("<inspector>:1:") and "^" in error

        # back to the area scan, a breakpoint on the plan a pallet triggers, then the pallet
        page.fill("#command", "!pick_new_pallet()")
        page.press("#command", "Enter")
        expect(page.locator("#command-ok")).to_contain_text("pick_new_pallet", timeout=WAIT)
        expect(page.locator("#command-error")).to_be_hidden()
        plan = page.locator("[data-testid=plan]", has_text='+pallet("_", "_")')
        plan_id = int(plan.get_attribute("data-plan"))
        with page.expect_response(lambda r: "/api/breakpoints" in r.url, timeout=WAIT):
            plan.locator("input[type=checkbox]").check()  # the page asks for the list once it is set
        assert inspector.breakpoints() == {"forklift": [plan_id]}
        page.fill("#command", "+pallet(1.0, 0.5)")
        page.press("#command", "Enter")
        expect(page.locator("#command-ok")).to_contain_text("+pallet(1.0, 0.5)", timeout=WAIT)
        page.click("#resume")
        expect(page.locator("#breakpoint-hit")).to_be_visible(timeout=WAIT)
        expect(page.locator("#breakpoint-hit")).to_contain_text('+pallet("_", "_") >> [stop_robot(), set_stage("pick")] (forklift.pfa:33)')
        chosen = page.locator("[data-testid=candidate].chosen")
        expect(chosen).to_have_attribute("data-plan", str(plan_id), timeout=WAIT)
        expect(page.locator("[data-testid=decision-event]")).to_contain_text("+pallet(")
        _shot(page, "inspector-breakpoint.png")

        # a candidate's file:line opens the source at that line, beside the plan's text
        chosen.locator("a.loc").click()
        expect(page.locator("[data-testid=source-here]")).to_contain_text('+pallet("_", "_")')
        expect(page.locator("[data-testid=source-plan]")).to_contain_text(f"plan #{plan_id}")
        _shot(page, "inspector-source.png")

        # run on: the plan the pallet triggered takes the forklift to its pick stage
        page.click("#resume")
        expect(page.locator("#breakpoint-hit")).to_be_hidden(timeout=WAIT)
        expect(page.locator("[data-testid=agent-forklift] [data-testid=agent-stage]")).to_have_text("pick", timeout=WAIT)
    finally:
        inspector.close()
        _fresh_warehouse()


def test_a_recordings_timeline_scrubs_back_to_cycle_1(open_page, tmp_path):
    recording = tmp_path / "forklift.rec"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", "--record", str(recording),
                           str(FORKLIFT), "--max-cycles", "300"], capture_output=True, env=env, cwd=ROOT, timeout=120)
    assert done.returncode == 124, done.stderr  # stopped by --max-cycles, as asked
    _fresh_warehouse()
    inspector = inspect_recording(str(recording), str(FORKLIFT))
    try:
        agent = inspector.overview()["agents"][0]
        assert agent["first_cycle"] <= 1 and agent["last_cycle"] >= 250
        page = open_page(inspector)
        expect = sync_api.expect
        expect(page.locator("#status")).to_contain_text("recording", timeout=WAIT)
        expect(page.locator("#cycle")).to_have_text(str(agent["last_cycle"]), timeout=WAIT)
        page.eval_on_selector("#timeline", "el => { el.value = 1; el.dispatchEvent(new Event('input')); }")
        expect(page.locator("#cycle")).to_have_text("1")
        then = inspector.state(agent["name"], 1)
        want = sorted(b["text"] for b in then["beliefs"])
        assert want != sorted(b["text"] for b in inspector.state(agent["name"])["beliefs"])  # cycle 1 differs
        page.wait_for_function(
            "want => JSON.stringify([...document.querySelectorAll('[data-testid=belief]')]"
            ".map(b => b.dataset.text).sort()) === JSON.stringify(want)", arg=want, timeout=WAIT)
        page.click("#live")
        expect(page.locator("#cycle")).to_have_text(str(agent["last_cycle"]), timeout=WAIT)
    finally:
        inspector.close()
        _fresh_warehouse()


def test_ten_thousand_beliefs_stay_usable(open_page, tmp_path):
    path = tmp_path / "many.pfa"
    path.write_text("option virtual_time = True\nbelief " + ", ".join(f"item{i}/1" for i in range(10))
                    + ', marker/1\n+marker("X") >> [ ]\n')
    engine = build_engine(load_program(str(path)), default=False, name="many")
    for i in range(10_000):
        engine.assert_belief((f"item{i % 10}", (i,)))
    inspector = Inspector(engine, programs={"many": str(path)}, paused=True, speed=0)
    inspector.start()
    try:
        assert inspector.step(1)["ok"]
        assert inspector.state("many")["beliefs"] is None  # too many to send at once: names and counts
        page = open_page(inspector)
        expect = sync_api.expect
        expect(page.locator("[data-testid=group]")).to_have_count(10, timeout=WAIT)
        expect(page.locator("#belief-total")).to_have_text("(10000)")
        expect(page.locator("[data-testid=group-item3] [data-testid=count]")).to_have_text("1000")
        assert page.locator("[data-testid=belief]").count() == 0  # collapsed: counts, no rows
        assert page.locator("[data-testid=event]").count() <= 101  # 10,000 +item events queued, a page shown
        page.fill("#belief-filter", "item3")
        expect(page.locator("[data-testid=group]")).to_have_count(1)
        page.click("[data-testid=group-item3]")
        expect(page.locator("[data-testid=belief]")).to_have_count(50, timeout=WAIT)
        page.click("[data-testid=more-item3]")
        expect(page.locator("[data-testid=belief]")).to_have_count(250, timeout=WAIT)
        assert all(t.startswith("item3(") for t in page.eval_on_selector_all(
            "[data-testid=belief]", "bs => bs.map(b => b.dataset.text)"))
        page.fill("#belief-filter", "")
        expect(page.locator("[data-testid=group]")).to_have_count(10)
    finally:
        inspector.close()


ALICE = """\
option virtual_time = True
belief go/0

+go() >> [ send("bob", "tell", "hello", 1), send("bob", "tell", "secret", 2) ]
"""
BOB = """\
option virtual_time = True
belief hello/1
accept tell hello / 1

+hello("X") >> [ ]
"""


def test_a_system_shows_each_agent_and_the_messages_between_them(open_page, tmp_path):
    from profeta_lang.agents.system import System

    system = System()
    paths = {}
    for name, text in (("alice", ALICE), ("bob", BOB)):
        paths[name] = tmp_path / f"{name}.pfa"
        paths[name].write_text(text)
        system.add(build_engine(load_program(str(paths[name])), clock=system.clock, default=False, name=name,
                                reporter=lambda d: None))
    inspector = Inspector(system, programs={k: str(v) for k, v in paths.items()}, paused=True, speed=0)
    inspector.start()
    try:
        page = open_page(inspector)
        expect = sync_api.expect
        expect(page.locator("#agents li")).to_have_count(2, timeout=WAIT)
        page.click("[data-testid=agent-alice]")
        expect(page.locator("[data-testid=agent-alice]")).to_have_class(re.compile(r"\bselected\b"), timeout=WAIT)
        page.fill("#command", "+go()")
        page.press("#command", "Enter")
        expect(page.locator("#command-ok")).to_contain_text("+go()", timeout=WAIT)
        page.fill("#step-count", "3")
        page.click("#step")
        expect(page.locator("[data-testid=agent-bob] [data-testid=agent-cycle]")).to_have_text("3", timeout=WAIT)
        expect(page.locator("[data-testid=message]")).to_have_count(2, timeout=WAIT)  # alice's two, out
        page.click("[data-testid=agent-bob]")
        hello = page.locator("[data-testid=belief][data-text='hello(1)']")
        expect(hello).to_contain_text("from alice", timeout=WAIT)
        dropped = page.locator("[data-testid=message].dropped")
        expect(dropped).to_have_count(1)
        expect(dropped).to_contain_text("secret(2)")
        expect(page.locator("[data-testid=message]:not(.dropped)")).to_contain_text("hello(1)")
    finally:
        inspector.close()
