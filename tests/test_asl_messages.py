""".asl and .pfa agents in one system, on one clock and one bus, talking (R32 in docs/semantics.md).

Each test writes its own small programs (none of Jason's files is in this
repository), runs them with ``profeta run a.asl b.pfa --virtual-time`` and
checks what the agents print.
"""

from __future__ import annotations

import json
from pathlib import Path

from profeta_lang.cli import main

SELLER = """
stock(apple, 3).
+price(P)[source(S)] : price(P)[source(buyer)] <- .print("price ", P, " from ", S); .send(S, tell, offer(apple, P, [1, "two"])).
+!sell(Item)[source(S)] : stock(Item, N) <- .print("selling ", Item, " to ", S); .send(S, achieve, pay(Item, 10)).
+paid(Item, Amount)[source(S)] <- .print(S, " paid ", Amount, " for ", Item);
    .send(S, askOne, budget(X), budget(B)); .print("budget ", B);
    .send(S, askOne, wallet(W), Answer); .print("wallet ", Answer);
    .send(S, askOne, budget(_)).
+budget(B)[source(S)] <- .print("told budget ", B, " by ", S); .send(S, tell, done).
"""

BUYER = """
belief offer/3, budget/1, wallet/1, done/0
goal pay/2, main/0
accept tell offer/3, tell done/0, achieve pay/2, ask budget/1, ask wallet/1

believe budget(42)

main() >> [ send("seller", "tell", "price", 10), send("seller", "achieve", "sell", "apple") ]
+offer("I", "P", "L") / source("S") >> [ show_line("offer of", "I", "at", "P", "L", "from", "S") ]
pay("I", "A") / source("S") >> [ show_line("paying", "A", "for", "I"), send("S", "tell", "paid", "I", "A") ]
+done() >> [ show_line("done"), halt() ]

achieve main()
"""


def _run(tmp_path: Path, capsys, files: dict[str, str], *extra: str) -> tuple[int, list[str], str]:
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    code = main(["run", "-q", "--virtual-time", *extra, *(str(tmp_path / name) for name in files)])
    out, err = capsys.readouterr()
    return code, out.splitlines(), err


def test_r32_asl_and_pfa_agents_talk_in_one_system(tmp_path, capsys):
    code, out, err = _run(tmp_path, capsys, {"seller.asl": SELLER, "buyer.pfa": BUYER})
    assert code == 0, err
    assert "Traceback" not in err
    assert out == [
        "[seller] price 10 from buyer",                      # tell: price(10)[source(buyer)], +price event
        "[buyer] offer of apple at 10 [1, 'two'] from seller",  # atoms are strings, lists lists
        "[seller] selling apple to buyer",                   # achieve .pfa -> .asl, "apple" is the atom apple
        "[buyer] paying 10 for apple",                       # achieve .asl -> .pfa
        "[seller] buyer paid 10 for apple",
        "[seller] budget 42",                                # askOne with an answer: the .pfa runtime answers
        "[seller] wallet false",                             # nothing known: untell, Jason's false
        "[seller] told budget 42 by buyer",                  # askOne without one: the answer is a belief
        "[buyer] done",
    ]


def test_r32_the_mixed_run_is_the_same_every_time(tmp_path, capsys):
    runs = [_run(tmp_path, capsys, {"seller.asl": SELLER, "buyer.pfa": BUYER}) for _ in range(2)]
    assert runs[0] == runs[1]


def test_r32_one_clock_for_both_kinds(tmp_path, capsys):
    # On one virtual clock: the .pfa agent's message at t=3 falls between the .asl agent's t=1 and t=5.
    code, out, err = _run(tmp_path, capsys, {
        "a.asl": """
!go.
+!go <- .wait(1000); .print("t=1"); .wait(4000); .print("t=5").
+late[source(S)] <- .print("told by ", S).
""",
        "p.pfa": """
belief late/0
goal main/0
main() >> [ wait(3.0), send("a", "tell", "late") ]
achieve main()
""",
    })
    assert "Traceback" not in err
    assert out == ["[a] t=1", "[a] told by p", "[a] t=5"], err


def test_r32_untell_and_signal(tmp_path, capsys):
    code, out, err = _run(tmp_path, capsys, {
        "a.asl": """
+price(P)[source(S)] <- .print("+price ", P); .send(S, untell, mine(1)).
-price(P)[source(S)] <- .print("-price ", P).
+bump(N)[source(S)] <- .count(bump(_), C); .print("bump ", N, " kept ", C).
""",
        "p.pfa": """
belief price/1, mine/1
reactor bump/1
goal main/0
accept untell mine/1
main() >> [ +mine(1), send("a", "tell", "price", 3), send("a", "signal", "bump", 1) ]
-mine("X") / source("S") >> [ show_line("untold", "X", "by", "S"), send("a", "untell", "price", 3) ]
achieve main()
""",
    })
    assert "Traceback" not in err
    # One message a cycle for a Jason agent: the signal waits behind the tell, then the untell behind it.
    assert out == ["[a] +price 3", "[p] untold 1 by a", "[a] -price 3", "[a] bump 1 kept 0"], err


def test_r32_an_ask_from_a_pfa_agent_is_answered_by_the_asl_agent(tmp_path, capsys):
    code, out, err = _run(tmp_path, capsys, {
        "a.asl": "price(apple, 10).",
        "p.pfa": """
belief price/2
goal main/0
main() >> [ send("a", "ask", "price", "pear", 1), send("a", "ask", "price", "apple", 10) ]
+price("I", "P") / source("S") >> [ show_line("price of", "I", "is", "P", "says", "S") ]
achieve main()
""",
    })
    assert "Traceback" not in err
    assert out == ["[p] price of apple is 10 says a"], err


def test_r32_what_a_pfa_agent_cannot_take_fails_the_send(tmp_path, capsys):
    code, out, err = _run(tmp_path, capsys, {
        "a.asl": """
!g1. !g2. !g3.
+!g1 <- .send(p, askAll, price(X), L).
+!g2 <- .send(p, tellHow, "+!h <- .print(h).").
+!g3 <- .send(nobody, tell, hi).
-!G[error(E), error_msg(M)] <- .print(G, " failed: ", E, ": ", M).
""",
        "p.pfa": "belief price/1\n",
    })
    assert "Traceback" not in err
    assert out == [
        "[a] g1 failed: ia_failed: p is a .pfa agent: it takes tell, untell, achieve and askOne, not askAll "
        "(docs/jason.md)",
        "[a] g2 failed: ia_failed: p is a .pfa agent: it takes tell, untell, achieve and askOne, not tellHow "
        "(docs/jason.md)",
        "[a] g3 failed: unknown_receiver: there is no agent named nobody",
    ], err


def test_r32_two_agents_of_one_name_are_a_usage_error(tmp_path, capsys):
    code, out, err = _run(tmp_path, capsys, {"x.asl": "!g. +!g <- .print(hi).", "x.pfa": "belief b/0\n"})
    assert code == 2
    assert "an agent named 'x' is on this bus already" in err
    assert "Traceback" not in err


# ---------------------------------------------------------------- the tools of a mixed run


def test_a_mixed_run_records_both_sides_and_replays_the_same_output(tmp_path, capsys):
    rec = str(tmp_path / "run-{name}.jsonl")
    live = _run(tmp_path, capsys, {"seller.asl": SELLER, "buyer.pfa": BUYER}, "--record", rec)
    assert live[0] == 0 and "Traceback" not in live[2]
    asl = [json.loads(line) for line in (tmp_path / "run-asl.jsonl").read_text().splitlines()]
    assert asl[0]["gateway"] == "bus" and list(asl[0]["pfa"]) == ["buyer"]
    # What the .pfa agent told the .asl one is in the .asl side's recording, at the round it came.
    assert {"r": 1, "deliver": {"from": "buyer", "to": "seller", "performative": "tell", "content": "price(10)",
                                "id": "buyer:1", "reply_to": None}} in asl
    assert any(line.get("send", {}).get("content") == "pay(apple,10)" and line["ok"] for line in asl)
    assert (tmp_path / "run-buyer.jsonl").is_file()
    replayed = _run(tmp_path, capsys, {}, str(tmp_path / "seller.asl"), str(tmp_path / "buyer.pfa"), "--replay", rec)
    assert replayed == live


def test_a_mixed_replay_gives_the_same_failed_sends(tmp_path, capsys):
    files = {"a.asl": """
!g1. !g3.
+!g1 <- .send(p, askAll, price(X), L).
+!g3 <- .send(nobody, tell, hi).
-!G[error(E)] <- .print(G, " failed: ", E).
""", "p.pfa": "belief price/1\n"}
    rec = str(tmp_path / "r-{name}.jsonl")
    live = _run(tmp_path, capsys, files, "--record", rec)
    assert live[1] == ["[a] g1 failed: ia_failed", "[a] g3 failed: unknown_receiver"], live[2]
    assert _run(tmp_path, capsys, {}, *(str(tmp_path / n) for n in files), "--replay", rec)[:2] == live[:2]


def test_replaying_a_mixed_recording_with_other_programs_is_refused_in_one_line(tmp_path, capsys):
    rec = str(tmp_path / "run-{name}.jsonl")
    _run(tmp_path, capsys, {"seller.asl": SELLER, "buyer.pfa": BUYER}, "--record", rec)
    (tmp_path / "buyer.pfa").write_text(BUYER + "\n", encoding="utf-8")  # edited since
    code, out, err = _run(tmp_path, capsys, {}, str(tmp_path / "seller.asl"), str(tmp_path / "buyer.pfa"),
                          "--replay", rec)
    assert code == 3 and out == []
    assert err.count("\n") == 1 and "a replay needs the same programs" in err and "Traceback" not in err
    # The .asl side's recording alone, as if the .asl agents had run by themselves: refused too.
    code, out, err = _run(tmp_path, capsys, {}, str(tmp_path / "seller.asl"), "--replay",
                          str(tmp_path / "run-asl.jsonl"))
    assert code == 3 and err.strip() == (
        f"profeta: {tmp_path / 'run-asl.jsonl'} was recorded beside the .pfa agents buyer, not with no agents "
        "outside the .asl ones: a replay needs the same programs")


def test_a_mixed_run_traces_the_asl_agents_too(tmp_path, capsys):
    _run(tmp_path, capsys, {"seller.asl": SELLER, "buyer.pfa": BUYER})
    code = main(["run", "--virtual-time", "--trace", str(tmp_path / "seller.asl"), str(tmp_path / "buyer.pfa")])
    err = capsys.readouterr().err
    assert code == 0
    assert "[seller] cycle 2  t=0.000" in err and "  recv  tell price(10)  from buyer  (buyer:1)" in err
    assert "[buyer]   send  tell price(10) to seller  [buyer:1]" in err
    code, out, err = _run(tmp_path, capsys, {}, str(tmp_path / "seller.asl"), str(tmp_path / "buyer.pfa"),
                          "--trace-json", str(tmp_path / "t-{name}.jsonl"))
    assert code == 0, err
    records = [json.loads(line) for line in (tmp_path / "t-asl.jsonl").read_text().splitlines()]
    assert {"agent": "seller", "cycle": 2, "time": 0.0, "kind": "receive", "id": "buyer:1", "from": "buyer",
            "to": "seller", "message": "tell price(10)", "reply_to": None} in records
    assert (tmp_path / "t-buyer.jsonl").read_text()


def test_a_mixed_run_needs_name_in_the_paths_of_its_files(tmp_path, capsys):
    code, out, err = _run(tmp_path, capsys, {"seller.asl": SELLER, "buyer.pfa": BUYER}, "--record",
                          str(tmp_path / "one.jsonl"))
    assert code == 2 and "--record needs {name} in the path" in err and "asl for the .asl agents" in err
