"""The simulated warehouse on its own (no engine): graph, planner, motion, lift, forks, scanners."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

PROGRAMS = Path(__file__).resolve().parent.parent / "programs"
if str(PROGRAMS) not in sys.path:
    sys.path.insert(0, str(PROGRAMS))

from warehouse import bindings  # noqa: E402
from warehouse.geometry import Point, distance  # noqa: E402
from warehouse.graph import Graph, NoRoute  # noqa: E402
from warehouse.layout import NODES, build_graph  # noqa: E402
from warehouse.robot import Pose  # noqa: E402
from warehouse.scenario import (  # noqa: E402
    SCENARIO_DIR,
    ScenarioError,
    load_scenario,
    parse_scenario,
    select_scenario,
)
from warehouse.world import OBSTACLE_RANGE, SAFETY_RANGE, World  # noqa: E402


def make_world(**scenario) -> World:
    """A world for ``scenario`` (a dict as in a scenario file), logging into a buffer."""
    return World(parse_scenario(scenario), out=io.StringIO())


def place(world: World, node: str, heading: float, dx: float = 0.0, dy: float = 0.0) -> None:
    x, y = NODES[node]
    world.motion.pose = Pose(x + dx, y + dy, heading)


def run_until_idle(world: World, limit: float = 600.0) -> None:
    while not world.motion.idle and world.now < limit:
        world.advance(0.5)


@pytest.fixture(autouse=True)
def _no_current_world():
    bindings.reset_world()
    yield
    bindings.reset_world()


# ---------------------------------------------------------------- graph and planner


def test_edges_are_as_long_as_the_distance_between_their_nodes():
    g = build_graph()
    for a, b in g.edges:
        assert g.edge_length(a, b) == pytest.approx(distance(g.nodes[a], g.nodes[b]))
    assert g.edge_length("c1", "c2") == pytest.approx(3.0)


def test_route_is_the_shortest_path_of_the_graph():
    g = build_graph()
    r = g.route(g.nodes["p"], "start")
    assert r.nodes == ("w2", "start")
    assert r.length == pytest.approx(19.0)


def test_route_from_a_point_on_an_edge_may_start_either_way():
    g = build_graph()
    # 1 m east of m1 on m1-m2: going west is shorter to w2, east to n2
    here = (13.0, 12.0)
    assert g.route(here, "w2").nodes == ("m1", "w2")
    assert g.route(here, "n2").nodes == ("m2", "n2")


def test_route_from_off_the_roads_joins_at_the_nearest_node():
    g = build_graph()
    slot = (NODES["c3"][0], NODES["c3"][1] + 1.4)
    assert g.route(slot, "m1").nodes == ("c3", "m1")


def test_excluding_the_node_nearest_a_point_really_reroutes():
    g = build_graph()
    here = (27.51, 12.0)  # on m2-n2, nearer n2: where Program 1 meets the worker
    plain = g.route(here, "dep2")
    assert "n2" in plain.nodes
    excluded = g.nearest_node(here)
    assert excluded == "n2"
    detour = g.route(here, "dep2", excluded)
    assert "n2" not in detour.nodes
    assert detour.nodes[0] == "m2"  # turns back: the only road off the edge avoiding n2
    assert detour.length > plain.length


def test_excluding_the_target_or_cutting_it_off_is_no_route():
    g = build_graph()
    with pytest.raises(NoRoute, match="excluding"):
        g.route(g.nodes["p"], "start", excluded="start")
    with pytest.raises(NoRoute, match="unknown destination"):
        g.route(g.nodes["p"], "dep9")
    small = Graph()
    for name, x in (("a", 0), ("b", 1), ("c", 2)):
        small.add_node(name, x, 0)
    small.add_edge("a", "b")
    small.add_edge("b", "c")
    with pytest.raises(NoRoute, match="avoiding b"):
        small.route((0.0, 0.0), "c", excluded="b")


_NAMES = sorted(NODES)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(_NAMES), st.sampled_from(_NAMES), st.sampled_from(_NAMES))
def test_routes_avoid_the_excluded_node_and_are_never_shorter(src, dst, excl):
    g = build_graph()
    if dst in (src, excl) or excl == src:
        return
    plain = g.route(g.nodes[src], dst)
    try:
        detour = g.route(g.nodes[src], dst, excl)
    except NoRoute:
        return
    assert excl not in detour.nodes
    assert detour.nodes[-1] == dst
    assert detour.length >= plain.length - 1e-9


# ---------------------------------------------------------------- motion


def test_move_to_rotates_then_drives_and_completes_once():
    w = make_world()
    w.drive_straight("c1")  # from p (3, 3) heading 90 to (6, 22)
    w.advance(5.0)
    assert not w.take_path_completed()
    run_until_idle(w)
    assert w.motion.pose.point == Point(*NODES["c1"])
    assert w.take_path_completed()
    assert not w.take_path_completed()
    assert w.motion.odometer == pytest.approx(distance(NODES["p"], NODES["c1"]))


def test_commands_run_in_order_and_stop_drops_them_without_completing():
    w = make_world()
    w.rotate_to(0)
    w.forward_slow(1.0)
    w.forward_slow(-0.5)
    run_until_idle(w)
    assert (round(w.motion.pose.x, 6), round(w.motion.pose.y, 6), w.motion.pose.heading) == (3.5, 3.0, 0.0)
    assert w.take_path_completed()  # one path: the queue drained once
    w.drive_straight("s1")
    w.advance(2.0)
    w.stop_robot()
    w.advance(5.0)
    assert w.motion.idle
    assert not w.take_path_completed()
    assert 3.5 < w.motion.pose.x < 12.0


def test_integration_does_not_depend_on_how_far_the_clock_jumps():
    def drive() -> World:
        w = make_world(pallets={"c2": "a"})
        w.drive_route("dep1")
        return w

    fine, coarse = drive(), drive()
    for _ in range(6000):
        fine.advance(0.01)
    coarse.advance(60.0)
    assert fine.t_ms == coarse.t_ms == 60000
    assert fine.motion.pose == coarse.motion.pose
    assert fine.motion.odometer == coarse.motion.odometer
    assert fine.out.getvalue() == coarse.out.getvalue()


def test_a_route_is_planned_from_where_the_queued_motion_ends():
    w = make_world()
    w.rotate_to(0)
    w.forward_slow(9.0)  # will end at s1 (12, 3)
    route = w.drive_route("s2")
    assert route.nodes == ("s2",)  # from s1 straight on, not back via p
    run_until_idle(w)
    assert w.motion.pose.point == Point(*NODES["s2"])


# ---------------------------------------------------------------- lift, forks, pallets


def test_lift_reports_each_new_cm_while_moving_and_stops_at_the_top():
    w = make_world()
    w.lift.up()
    seen = []
    for _ in range(30):
        w.advance(0.01)
        h = w.take_lift()
        if h is not None:
            seen.append(h)
    assert seen == [0, 1, 2, 3]  # 100 mm/s: one cm each 0.1 s
    w.advance(30.0)
    assert w.lift.height_mm == 1500 and w.lift.direction == 0
    assert w.take_lift() is None


def fork_c1(w: World, lateral: float = 0.0) -> None:
    place(w, "c1", 90.0, dx=lateral)
    w.activate_bumpers()
    w.forward_slow(2.0)


def test_forks_press_a_pallet_bump_once_and_block_the_motion():
    w = make_world(pallets={"c1": "pallet-type-a"})
    fork_c1(w)
    w.advance(20.0)
    assert w.motion.pose.y == pytest.approx(NODES["c1"][1] + 1.4)  # face of the pallet
    assert w.take_bump()
    assert not w.take_bump()
    assert not w.take_path_completed()  # blocked, not completed


def test_forks_off_the_pallet_axis_miss_it():
    w = make_world(pallets={"c1": "pallet-type-a"})
    fork_c1(w, lateral=0.3)
    w.advance(20.0)
    assert not w.take_bump()
    assert w.take_path_completed()


def test_lifting_picks_the_pallet_and_lowering_in_a_depot_delivers_it():
    w = make_world(pallets={"c1": "pallet-type-a"}, bring_to={"pallet-type-a": "dep1"})
    fork_c1(w)
    w.advance(20.0)
    w.stop_robot()
    w.lift.up()
    w.advance(5.0)
    w.lift.stop()
    pallet = w.pallets[0]
    assert w.carried is pallet and pallet.on_forks and pallet.station is None
    w.identify_pallet_type()
    assert w.take_identification() == "pallet-type-a"
    w.drive_route("dep1")
    run_until_idle(w)
    w.lift.down()
    w.advance(5.0)
    assert w.carried is None and not pallet.on_forks
    assert w.depot_at(pallet.position) == "dep1"
    assert "delivered pallet c1 (pallet-type-a) to dep1" in w.out.getvalue()
    assert [p for p in w.check() if "pallet" in p and "robot" not in p] == []


# ---------------------------------------------------------------- scanners


def test_side_scanner_sees_a_slot_pallet_only_when_on_and_beside_it():
    w = make_world(pallets={"c2": "pallet-type-a"})
    place(w, "c2", 0.0)
    assert w.scan() is None  # off
    w.activate_scanner()
    assert w.scan() == ("c2", 2.0, 0.0)
    place(w, "c2", 0.0, dx=-0.2)
    assert w.scan() is None  # beam not on the pallet
    place(w, "c2", 180.0)
    assert w.scan() is None  # looking the other way


def test_pallet_scanner_retracts_a_pallet_it_no_longer_sees():
    w = bindings.set_world(make_world(pallets={"c2": "pallet-type-a"}))
    sensor = bindings.PalletScanner()
    w.activate_scanner()
    place(w, "c2", 0.0)
    seen = sensor.sense()
    assert seen == bindings.pallet(2.0, 0.0)
    assert sensor.sense() is None  # unchanged
    place(w, "c2", 90.0)
    gone = sensor.sense()
    assert gone == -bindings.pallet(2.0, 0.0)  # so the next sighting raises +pallet again (R04)


def test_front_scanner_reports_a_person_once_per_motion_command():
    w = make_world(obstacles=[{"name": "bob", "segment": ["p", "w2"], "at": 0.5, "time": 0, "duration": 100}])
    w.drive_straight("w2")
    w.advance(10.0)
    assert w.take_obstacle()
    ahead = 7.5 - w.motion.pose.y
    assert 0 < ahead <= OBSTACLE_RANGE
    assert not w.take_obstacle()
    w.stop_robot()
    w.drive_straight("w2")
    w.advance(0.05)
    assert w.take_obstacle()  # a new command meets the same person again (held by the safety field)


def test_safety_field_holds_the_robot_until_the_person_leaves():
    w = make_world(obstacles=[{"name": "bob", "segment": ["p", "w2"], "at": 0.5, "time": 0, "duration": 30}])
    w.drive_straight("w2")
    w.advance(20.0)
    assert 7.5 - w.motion.pose.y >= SAFETY_RANGE - 1e-9  # never closer than the field
    assert not w.motion.idle
    run_until_idle(w)
    assert w.motion.pose.point == Point(*NODES["w2"])
    assert "bob leaves road p-w2" in w.out.getvalue()


def test_a_person_beside_the_road_is_not_an_obstacle():
    w = make_world(obstacles=[{"name": "bob", "segment": ["w2", "m1"], "at": 0.1, "time": 0, "duration": 100}])
    w.drive_straight("w2")  # passes 0.9 m west of bob, who stands at (3.9, 12)
    run_until_idle(w)
    assert not w.take_obstacle()


# ---------------------------------------------------------------- scenarios, end state


def test_every_scenario_file_loads():
    names = sorted(p.stem for p in SCENARIO_DIR.glob("*.json"))
    assert "default" in names
    for name in names:
        sc = load_scenario(name)
        assert sc.name == name


def test_default_scenario_has_mixed_pallets_and_an_obstacle():
    sc = load_scenario("default")
    assert len(sc.pallets) >= 3 and len({t for _, t in sc.pallets}) >= 2
    assert sc.obstacles


def test_scenario_is_chosen_by_name_then_environment_then_default(monkeypatch):
    monkeypatch.delenv("PROFETA_SCENARIO", raising=False)
    assert select_scenario().name == "default.json"
    monkeypatch.setenv("PROFETA_SCENARIO", "one_pallet")
    assert select_scenario().name == "one_pallet.json"
    assert select_scenario("no_pallets").name == "no_pallets.json"
    with pytest.raises(ScenarioError, match="no such scenario"):
        select_scenario("nowhere")


@pytest.mark.parametrize(
    "data, message",
    [
        ({"pallets": {"c9": "a"}}, "not a station"),
        ({"bring_to": {"a": "dep3"}}, "not a depot"),
        ({"obstacles": [{"segment": ["p", "c8"], "time": 1, "duration": 1}]}, "not a road"),
        ({"obstacles": [{"segment": ["p", "w2"], "duration": 1}]}, "needs numbers"),
        ({"palets": {}}, "unknown key 'palets'"),
    ],
)
def test_bad_scenarios_say_what_is_wrong(data, message):
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(data)


def test_end_state_check_names_each_problem():
    w = make_world(pallets={"c1": "pallet-type-a", "c2": "pallet-type-x"}, bring_to={"pallet-type-a": "dep1"})
    problems = w.check()
    assert "pallet c1 (pallet-type-a) should be at dep1 but is still at c1" in problems
    assert "pallet c2 (pallet-type-x) has no depot in bring_to; it is still at c2" in problems
    assert make_world().check() == []  # nothing to move, robot at p
    place(w, "w2", 90.0)
    assert any(p.startswith("robot is not parked") for p in w.check())


def test_log_lines_are_stamped_with_fixed_width_simulated_time():
    w = make_world(obstacles=[{"name": "bob", "segment": ["s1", "s2"], "at": 0.5, "time": 12.34, "duration": 1}])
    w.advance(14.0)
    lines = w.out.getvalue().splitlines()
    assert lines[0] == "[  12.340] bob steps onto road s1-s2 at (16.50, 3.00)"
    assert lines[1] == "[  13.340] bob leaves road s1-s2"


# ---------------------------------------------------------------- on an engine's clock, picture


class _FakeEngine:
    """Just what the world uses of an engine: a clock, a stage, halt()."""

    def __init__(self):
        from profeta_lang.core.clock import VirtualClock

        self.clock = VirtualClock()
        self.stage = None
        self.halted_with = None

    def halt(self, status=0):
        self.halted_with = status


def test_sync_follows_the_engine_clock_and_logs_stage_changes_and_long_silences():
    w = make_world()
    eng = _FakeEngine()
    w.sync(eng)
    eng.stage = "area-scan"
    eng.clock.sleep(0.01)
    w.sync()
    eng.clock.sleep(30.0)
    w.sync()
    assert w.t_ms == 30010
    assert w.out.getvalue().splitlines() == [
        "[   0.010] stage area-scan",
        "[   0.010] program blocked for 30.000 s (no sensor polled)",
    ]


def test_time_limit_ends_the_run_as_failed_and_halts_the_engine():
    w = World(parse_scenario({"pallets": {"c1": "a"}, "bring_to": {"a": "dep1"}, "time_limit": 5}), out=io.StringIO())
    eng = _FakeEngine()
    w.sync(eng)
    eng.clock.sleep(6.0)
    w.sync()
    assert w.outcome is not None and not w.outcome.ok
    assert w.outcome.problems[0].startswith("time limit of 5 s reached")
    assert eng.halted_with == 1
    assert "result: FAILED" in w.out.getvalue()


def test_real_time_pacing_sleeps_on_the_wall_clock_only():
    class Wall:
        def __init__(self):
            self.slept = []

        def now(self):
            return 0.0

        def sleep(self, s):
            self.slept.append(s)

    w = make_world()
    w.real_time = True
    eng = _FakeEngine()
    w.sync(eng)
    w._wall = Wall()
    eng.clock.sleep(2.0)
    w.sync()
    assert w._wall.slept == [pytest.approx(2.0)]


def test_svg_picture_is_well_formed_and_deterministic():
    import xml.dom.minidom

    from warehouse.svg import render_svg

    def picture():
        w = make_world(pallets={"c3": "a"}, obstacles=[{"name": "bob", "segment": ["s1", "s2"], "time": 0, "duration": 9}])
        w.drive_route("dep2")
        w.advance(30.0)
        return render_svg(w)

    svg = picture()
    doc = xml.dom.minidom.parseString(svg)
    assert doc.documentElement.tagName == "svg"
    assert len(doc.getElementsByTagName("polyline")) == 1  # the path driven
    assert svg == picture()


def test_an_action_with_no_route_logs_why_and_fails():
    w = bindings.set_world(make_world())
    action = bindings.dijkstra_move_to_excluding("start", 3.0, 22.0)
    with pytest.raises(NoRoute):
        action.execute()
    assert 'dijkstra_move_to_excluding("start", 3.0, 22.0): no route: cannot reach start while excluding start' in w.out.getvalue()
