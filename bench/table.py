"""The benchmark's table: the rows' cells under their column titles, in Markdown (readable as plain text too)."""

from __future__ import annotations

__all__ = ["COLUMNS", "table"]

COLUMNS = (
    ("label", "workload"),
    ("size", "size"),
    ("ours", "ours"),
    ("peer", "python-agentspeak"),
    ("ratio", "ratio"),
    ("peak", "peak memory (ours)"),
    ("peer_peak", "peak (peer)"),
    ("jason", "Jason 3.3"),
    ("jason_ratio", "vs Jason"),
    ("jason_peak", "peak (Jason)"),
    ("target", "target"),
    ("met", "met"),
)


def table(rows: list[dict]) -> str:
    """The rows as a Markdown table (readable as plain text too)."""

    def cell(row: dict, key: str) -> str:
        value = row.get(key)
        if key == "met":
            return {True: "yes", False: "NO", None: "-"}[value]
        return "-" if value is None else str(value)

    head = [title for _, title in COLUMNS]
    body = [[cell(row, key) for key, _ in COLUMNS] for row in rows]
    widths = [max(len(r[i]) for r in [head, *body]) for i in range(len(head))]
    lines = ["| " + " | ".join(h.ljust(w) for h, w in zip(head, widths)) + " |"]
    lines.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    lines += ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |" for r in body]
    return "\n".join(lines)
