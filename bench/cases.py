"""The benchmark's rows: each workload's calls, at which sizes, and how their results become a row with its target.

A :class:`Case` names the calls it needs (``(module, function, *int args)``
of ``bench/workloads``, run by ``bench.worker``; Jason's by ``bench.jason``)
and ``summarise``, which turns their results into the cells of the table
(:mod:`bench.table`); :func:`build_cases` makes every row, in table order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

__all__ = ["Call", "Case", "build_cases", "jason_work_s", "DEFAULT", "DEFAULT_PEER", "DEFAULT_JASON", "TINY",
           "TINY_PEER", "TINY_JASON", "SCALE", "TINY_SCALE"]

Call = tuple  # (module, function, *int args)


@dataclass
class Case:
    """One row of the table: the calls it needs and how to turn their results into the row."""

    workload: str
    label: str
    calls: dict[str, Call]
    summarise: Callable[[dict[str, dict]], dict]
    peer_calls: tuple[str, ...] = ()
    jason_calls: tuple[str, ...] = ()
    repeat: int = 1
    results: dict[str, dict] = field(default_factory=dict)


# ---------------------------------------------------------------- sizes

DEFAULT = {"W1": 1_000_000, "W2": 10_000, "W2L": 100_000, "W2S": 100_000, "W3": 100_000, "W4": 100_000, "W5": 100_000, "W6": 1_000, "W7": 10_000, "W8": 1,
           "W9": 100_000, "W10": 1_000, "W11": 2_000, "W12": 1_000, "W13": 3}
DEFAULT_PEER = {"W1": 100_000, "W2": 10_000, "W3a": 100_000, "W3b": 10_000}
TINY = {"W1": 200, "W2": 20, "W2L": 40, "W2S": 40, "W3": 200, "W4": 200, "W5": 200, "W6": 20, "W7": 40, "W8": 1, "W9": 200, "W10": 20, "W11": 20,
        "W12": 50, "W13": 1}
TINY_PEER = {"W1": 200, "W2": 20, "W3a": 200, "W3b": 200}
# Jason's W3b is quadratic in the queued events (bench/README.md): 100,000 would
# take a quarter of an hour, so it runs at 10,000 like python-agentspeak's.
DEFAULT_JASON = {"W1": 1_000_000, "W2": 10_000, "W3a": 100_000, "W3b": 10_000, "W12": 1_000}
TINY_JASON = {"W1": 200, "W2": 20, "W3a": 200, "W3b": 200, "W12": 50}
JASON_CALLS = ("jason", "jason_startup")
NOT_MEASURED = "not measured"
# W4 and W5 compare a small and a large configuration (the ratio is what counts).
SCALE = {"W4": (10, 10_000), "W5": (10, 100_000)}
TINY_SCALE = {"W4": (10, 100), "W5": (10, 1_000)}


def _n(x: float) -> str:
    return f"{x:,.0f}"


def _s(x: float) -> str:
    return f"{x:.3f} s" if x < 100 else f"{x:.0f} s"


def _mb(r: dict) -> str:
    return f"{r['peak_mb']:.0f} MB"


def jason_work_s(r: dict) -> float | None:
    """Jason's time for a row's work: the run's wall time less the start-up of an empty MAS.

    None when Jason was not measured or a run failed.
    """
    run, startup = r.get("jason"), r.get("jason_startup")
    if not run or not startup or "error" in run or "error" in startup:
        return None
    return max(run["seconds"] - startup["seconds"], 1e-3)


def _jason_cells(r: dict, ours_s: float, n: int, jn: int, text: Callable[[float, dict], str]) -> dict:
    """The Jason cells of a row: ``text(work seconds, run)``, the ratio per unit of work and the peak.

    The ratio is Jason's time per unit (count, agent, event) over ours, so it
    compares like with like when the two sizes differ.
    """
    if "jason" not in r:
        return {"jason": NOT_MEASURED}
    work = jason_work_s(r)
    if work is None:
        return {"jason": "failed (see results.json)"}
    run = r["jason"]
    return {
        "jason": text(work, run),
        "jason_ratio": f"{work * n / jn / ours_s:.1f}x",
        "jason_peak": _mb(run),
        "jason_factor": work * n / jn / ours_s,
    }


def _jason_calls(program: str, size: int) -> dict[str, Call]:
    return {"jason": ("jason", program, size), "jason_startup": ("jason", "startup")}


def build_cases(sizes: dict, peer_sizes: dict, scale: dict, jason_sizes: dict | None = None) -> list[Case]:
    """Every case, in table order."""
    cases: list[Case] = []
    jason_sizes = jason_sizes or DEFAULT_JASON

    # W1 -------------------------------------------------------------------
    n, pn, jn = sizes["W1"], peer_sizes["W1"], jason_sizes["W1"]

    def w1_jason(work: float, run: dict, n: int = n, jn: int = jn) -> str:
        return _s(work) + (f" for {_n(jn)}" if jn != n else "")

    def w1(n: int = n, pn: int = pn, jn: int = jn) -> Callable[[dict], dict]:
        def summarise(r: dict) -> dict:
            ours = r["ours"]
            row = {
                "size": f"{_n(n)} counts",
                "ours": _s(ours["seconds"]),
                "peak": _mb(ours),
                "target": ">= 4x Jason (< 1.5 s without it), >= 12x python-agentspeak, peak < 60 MB",
            }
            met = ours["peak_mb"] < 60
            row.update(_jason_cells(r, ours["seconds"], n, jn, w1_jason))
            # Issue 15: at least 4x Jason measured in the same run; without Jason, its 1.5 s on this machine.
            met = met and (row["jason_factor"] >= 4 if "jason_factor" in row else ours["seconds"] < 1.5)
            peer = r.get("peer")
            if peer:
                scaled = peer["seconds"] * n / pn
                ratio = scaled / ours["seconds"]
                row["peer"] = _s(peer["seconds"]) + (f" for {_n(pn)} ({_s(scaled)} scaled)" if pn != n else "")
                row["peer_peak"] = _mb(peer)
                row["ratio"] = f"{ratio:.1f}x"
                met = met and ratio >= 12
            row["met"] = met
            return row

        return summarise

    w1_calls = {"ours": ("w1_counting", "ours", n), "peer": ("w1_counting", "peer", pn), **_jason_calls("w1", jn)}
    cases.append(Case("W1", "W1", w1_calls, w1(), ("peer",), JASON_CALLS))
    pfa_calls = {"ours": ("w1_counting", "ours_pfa", n), **_jason_calls("w1", jn)}
    cases.append(Case("W1", "W1 (.pfa)", pfa_calls, w1(), (), JASON_CALLS))

    # W2 -------------------------------------------------------------------
    n, pn, jn = sizes["W2"], peer_sizes["W2"], jason_sizes["W2"]

    def w2_jason(work: float, run: dict, n: int = n, jn: int = jn) -> str:
        # The monitor's clock covers the run; the rest, parsing and cloning the agents, is the build.
        text = f"{_s(work)} ({work - run['agent_s']:.2f} build + {run['agent_s']:.2f} run)"
        return text + (f" for {_n(jn)}" if jn != n else "")

    def w2(r: dict, n: int = n, pn: int = pn, jn: int = jn) -> dict:
        ours = r["ours"]
        row = {
            "size": f"{_n(n)} agents x 5 counts",
            "ours": f"{_s(ours['seconds'])} ({ours['build_s']:.2f} build + {ours['run_s']:.2f} run)",
            "peak": _mb(ours),
            "target": ">= 10x python-agentspeak, >= 20x Jason",
            "met": None,
            **_jason_cells(r, ours["seconds"], n, jn, w2_jason),
        }
        if "jason_factor" in row:
            row["met"] = row["jason_factor"] >= 20
        peer = r.get("peer")
        if peer:
            scaled = peer["seconds"] * n / pn
            ratio = scaled / ours["seconds"]
            row["peer"] = f"{_s(peer['seconds'])} ({peer['build_s']:.2f} build + {peer['run_s']:.2f} run)"
            if pn != n:
                row["peer"] += f" for {_n(pn)}"
            row["peer_peak"] = _mb(peer)
            row["ratio"] = f"{ratio:.1f}x"
            row["met"] = ratio >= 10 and row["met"] is not False
        return row

    w2_calls = {"ours": ("w2_agents", "ours", n), "peer": ("w2_agents", "peer", pn), **_jason_calls("w2", jn)}
    cases.append(Case("W2", "W2", w2_calls, w2, ("peer",), JASON_CALLS))

    # W2-large: the same work at 100,000 agents, ours only (the peers take minutes and gigabytes).
    n = sizes["W2L"]

    def w2_large(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        per_agent = (ours["peak_mb"] - ours["base_mb"]) * 1024 / n
        return {
            "size": f"{_n(n)} agents x 5 counts",
            "ours": f"{_s(ours['seconds'])} ({ours['build_s']:.2f} build + {ours['run_s']:.2f} run)",
            "peak": f"{_mb(ours)} ({per_agent:.1f} KB/agent)",
            "target": "< 8 s, peak < 1 GB",
            "met": ours["seconds"] < 8 and ours["peak_mb"] < 1024,
        }

    cases.append(Case("W2", "W2-large", {"ours": ("w2_agents", "ours", n)}, w2_large))

    # W2-system: the same agents in one System (one clock, one bus), run in rounds; System.add must be linear.
    n = sizes["W2S"]

    def w2_system(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        return {
            "size": f"{_n(n)} agents in one system x 5 counts",
            "ours": f"{_s(ours['seconds'])} ({ours['build_s']:.2f} make + {ours['add_s']:.2f} add + {ours['run_s']:.2f} run)",
            "peak": _mb(ours),
            "target": "System.add linear: add < make",
            "met": ours["add_s"] < ours["build_s"],
        }

    cases.append(Case("W2", "W2-system", {"ours": ("w2_agents", "system", n)}, w2_system))

    # W3 -------------------------------------------------------------------
    n = sizes["W3"]
    for variant, queued, how in (("a", 0, "fed one at a time"), ("b", 1, "all queued first")):
        pn, jn = peer_sizes["W3" + variant], jason_sizes["W3" + variant]

        def w3_jason(work: float, run: dict, n: int = n, jn: int = jn) -> str:
            return f"{_s(work)} = {_n(jn / work)} events/s" + (f" ({_n(jn)} events)" if jn != n else "")

        def w3(r: dict, n: int = n, pn: int = pn, jn: int = jn, how: str = how, w3_jason: Callable = w3_jason) -> dict:
            ours = r["ours"]
            row = {
                "size": f"{_n(n)} events, {how}",
                "ours": f"{_s(ours['seconds'])} = {_n(ours['events_per_s'])} events/s",
                "peak": _mb(ours),
                "target": ">= 600,000 events/s",
                "met": ours["events_per_s"] >= 600_000,
                **_jason_cells(r, ours["seconds"], n, jn, w3_jason),
            }
            peer = r.get("peer")
            if peer:
                row["peer"] = f"{_n(peer['events_per_s'])} events/s" + (f" ({_n(pn)} events)" if pn != n else "")
                row["peer_peak"] = _mb(peer)
                row["ratio"] = f"{ours['events_per_s'] / peer['events_per_s']:.1f}x"
            return row

        calls = {"ours": ("w3_events", "ours", n, queued), "peer": ("w3_events", "peer", pn, queued), **_jason_calls("w3" + variant, jn)}
        cases.append(Case("W3", "W3" + variant, calls, w3, ("peer",), JASON_CALLS))

    # W4, W5 ---------------------------------------------------------------
    for name, function, what in (("W4", "plans", "plans"), ("W5", "beliefs", "unrelated beliefs")):
        n = sizes[name]
        small, big = scale[name]

        def scaling(r: dict, n: int = n, small: int = small, big: int = big, what: str = what) -> dict:
            a, b = r["small"], r["big"]
            ratio = b["us_per_event"] / a["us_per_event"]
            return {
                "size": f"{_n(n)} events; {_n(small)} vs {_n(big)} {what}",
                "ours": f"{a['us_per_event']:.2f} vs {b['us_per_event']:.2f} us/event",
                "peak": f"{a['peak_mb']:.0f} / {b['peak_mb']:.0f} MB",
                "ratio": f"{ratio:.2f} (large / small)",
                "target": "ratio < 1.3",
                "met": ratio < 1.3,
            }

        calls = {"small": ("w4_w5_scaling", function, n, small), "big": ("w4_w5_scaling", function, n, big)}
        cases.append(Case(name, name, calls, scaling, repeat=3))

    # W6 -------------------------------------------------------------------
    n = sizes["W6"]

    def w6(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        return {
            "size": f"{_n(n)} readings, 2 ms apart",
            "ours": f"median {ours['median_us']:.0f} us, p99 {ours['p99_us']:.0f} us, max {ours['max_us']:.0f} us",
            "peak": _mb(ours),
            "target": "median < 100 us, p99 < 1 ms",
            "met": ours["median_us"] < 100 and ours["p99_us"] < 1000,
        }

    cases.append(Case("W6", "W6", {"ours": ("w6_latency", "ours", n)}, w6))

    # W7 -------------------------------------------------------------------
    n = sizes["W7"]

    def w7(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        return {
            "size": f"{_n(n)} plans ({_n(ours['lines'])} lines)",
            "ours": _s(ours["seconds"]),
            "peak": _mb(ours),
            "target": "< 1 s",
            "met": ours["seconds"] < 1,
        }

    cases.append(Case("W7", "W7", {"ours": ("w7_compile", "ours", n)}, w7))

    # W8 -------------------------------------------------------------------
    def w8(r: dict) -> dict:
        ours = r["ours"]
        return {
            "size": f"default scenario, {_n(ours['cycles'])} cycles, {ours['virtual_s']:.0f} s simulated",
            "ours": f"{_s(ours['seconds'])} ({ours['run_s']:.2f} run) = {_n(ours['cycles_per_s'])} cycles/s",
            "peak": _mb(ours),
            "target": "report",
            "met": None,
        }

    cases.append(Case("W8", "W8", {"ours": ("w8_forklift", "ours", sizes["W8"])}, w8))
    cases.append(_waits_case(sizes, jason_sizes))
    cases.extend(_inspect_cases(sizes))
    cases.extend(_message_cases(sizes))
    cases.extend(_ros_cases(sizes))
    return cases


def _waits_case(sizes: dict, jason_sizes: dict) -> Case:
    """W12: intentions that wait on their own events (R24), woken in random order; Jason's ``.wait`` beside it."""
    n = sizes.get("W12", 1_000)
    jn = jason_sizes.get("W12", n)

    def w12(r: dict, n: int = n, jn: int = jn) -> dict:
        ours = r["ours"]
        row = {
            "size": f"{_n(n)} waiting intentions, woken in random order",
            "ours": f"{_n(ours['events_per_s'])} events/s; {ours['bytes_per_waiting']:,.0f} bytes per waiting intention",
            "peak": _mb(ours),
            "target": "report",
            "met": None,
        }
        jason = r.get("jason")
        if "jason" not in r:
            row["jason"] = NOT_MEASURED
        elif not jason or "error" in jason:
            row["jason"] = "failed (see results.json)"
        else:  # the agent times its own loop of wake-ups (agent_s), as ours is timed: start-up and spawning left out
            rate = jn / jason["agent_s"]
            row.update({"jason": f"{_n(rate)} events/s" + (f" ({_n(jn)} waiters)" if jn != n else ""),
                        "jason_ratio": f"{ours['events_per_s'] / rate:.1f}x", "jason_peak": _mb(jason),
                        "jason_factor": ours["events_per_s"] / rate})
        return row

    return Case("W12", "W12", {"ours": ("w12_waits", "ours", n), **_jason_calls("w12", jn)}, w12, (), JASON_CALLS)


def _inspect_cases(sizes: dict) -> list[Case]:
    """W13: the forklift with the inspector attached and its page read ten times a second; needs the inspect extra."""
    import importlib.util

    if importlib.util.find_spec("starlette") is None or importlib.util.find_spec("uvicorn") is None:
        return []

    def w13(r: dict) -> dict:
        o = r["ours"]
        return {
            "size": f"default scenario, {_n(o['cycles'])} cycles, page read {_n(o['reads'])} times, "
                    f"buffer {_n(o['buffer'])}, fastest of {o['runs']}",
            "ours": f"{o['seconds']:.2f} s inspected vs {o['plain_s']:.2f} s plain = {o['ratio']:.2f}x",
            "peak": _mb(o),
            "target": "<= 1.5x",
            "met": o["ratio"] <= 1.5,
        }

    return [Case("W13", "W13", {"ours": ("w13_inspect", "ours", sizes.get("W13", 3))}, w13)]


def _ros_cases(sizes: dict) -> list[Case]:
    """W11 (a ROS 2 message to the first action and back as a reply, two processes); needs the ros2 extra."""
    import importlib.util

    if importlib.util.find_spec("rclpy") is None:
        return []

    def w11(r: dict) -> dict:
        o = r["ours"]
        lost = o["sent"] - o["received"]
        return {
            "size": f"{_n(o['sent'])} messages at {_n(o['rate'])}/s, two processes",
            "ours": f"to first action: median {o['first_median_us']:.0f} us, p99 {o['first_p99_us']:.0f} us; "
                    f"reply back: median {o['trip_median_us']:.0f} us, p99 {o['trip_p99_us']:.0f} us; {lost} lost",
            "peak": _mb(o),
            "target": "reply median < 1 ms, p99 < 5 ms, none lost",
            "met": o["trip_median_us"] < 1000 and o["trip_p99_us"] < 5000 and lost == 0,
        }

    return [Case("W11", "W11", {"ours": ("w11_ros2", "ours", sizes.get("W11", 2000))}, w11)]


def _message_cases(sizes: dict) -> list[Case]:
    """W9 (round trips in one process and over Zenoh) and W10 (a thousand agents on the bus)."""
    from profeta_lang.agents.zenoh import zenoh_available

    n = sizes.get("W9", 100_000)

    def w9(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        return {"size": f"{_n(n)} round trips, 2 agents, one process", "ours": f"{_n(ours['round_trips_per_s'])} round trips/s",
                "peak": _mb(ours), "target": ">= 100,000 round trips/s", "met": ours["round_trips_per_s"] >= 100_000}

    cases = [Case("W9", "W9 (in process)", {"ours": ("w9_w10_messages", "in_process", n)}, w9)]
    if zenoh_available():
        zn = max(100, n // 50)

        def w9z(r: dict, zn: int = zn) -> dict:
            ours = r["ours"]
            return {"size": f"{_n(zn)} round trips + {_n(ours['burst'])} one way, 2 processes",
                    "ours": f"median {ours['median_us']:.0f} us, p99 {ours['p99_us']:.0f} us; {_n(ours['burst_per_s'])} msg/s",
                    "peak": _mb(ours), "target": "median <= 400 us, >= 20,000 msg/s one way",
                    "met": ours["median_us"] <= 400 and ours["burst_per_s"] >= 20_000}

        cases.append(Case("W9", "W9 (Zenoh)", {"ours": ("w9_w10_messages", "zenoh", zn, max(1000, n // 5))}, w9z))
    agents = sizes.get("W10", 1_000)

    def w10(r: dict, agents: int = agents) -> dict:
        ours = r["ours"]
        return {"size": f"{_n(agents)} agents x 100 messages", "ours": f"{_s(ours['seconds'])} ({ours['build_s']:.2f} build + "
                f"{ours['run_s']:.2f} run)", "peak": _mb(ours), "target": "< 5 s", "met": ours["seconds"] < 5}

    cases.append(Case("W10", "W10", {"ours": ("w9_w10_messages", "fleet", agents)}, w10))
    return cases
