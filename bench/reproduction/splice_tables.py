#!/usr/bin/python3
"""Puts the rows of a new make_report.py output into docs/reproduction.md and counts again.

Usage: splice_tables.py NEW.md [DOC.md] [--write]

NEW.md is `make_report.py ROOT` over the ensembles that were run again (ROOT need not hold all
of them: a row of NEW.md whose every measured cell says "not run" is left out); DOC.md (default docs/reproduction.md) keeps its other rows. In each of the sections
Tables 1-4, "The central finding" and "Checks and cost", a row of NEW.md replaces the DOC.md row
with the same key (the first two cells; the first cell in "Checks and cost"), and a row DOC.md
lacks goes after the last row of its section's table; the count at the
top of DOC.md is then made again from every row, as make_report.py makes it: an entry is a
numeric cell of a "continued" column (of "contact sums" for the second count), matched when it
carries make_report.py's mark; the ratios count at 1 % and 2 % only. Without --write it prints
the rows it would replace and the new count.
"""
import re
import sys

SECTIONS = ["## Table 1", "## Table 2", "## Table 3", "## Table 4", "## The central finding", "## Checks and cost"]
TABLE_NAMES = {"## Table 1": "T1", "## Table 2": "T2", "## Table 3": "T3", "## Table 4": "T4",
               "## The central finding": "ratios"}


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def is_row(line):
    return line.startswith("| ") and not line.startswith("|---")


def section_of(lines):
    """Section header (one of SECTIONS) of each line, or None."""
    out, current = [], None
    for line in lines:
        if line.startswith("## "):
            current = next((s for s in SECTIONS if line.startswith(s)), None)
        out.append(current)
    return out


def key(section, c):
    return (c[0],) if section == "## Checks and cost" else (c[0], c[1])


def table_rows(lines):
    """(section, key) -> line index of the data rows of each section's first table."""
    rows, seen_header = {}, set()
    for k, (line, sec) in enumerate(zip(lines, section_of(lines))):
        if sec is None or not is_row(line):
            continue
        c = cells(line)
        if sec not in seen_header:  # the table's header row
            seen_header.add(sec)
            header = c
            continue
        if len(c) != len(header_of(lines, sec)):
            continue
        rows[(sec, key(sec, c))] = k
    return rows


def header_of(lines, sec):
    for line, s in zip(lines, section_of(lines)):
        if s == sec and is_row(line):
            return cells(line)
    return []


NUMBER = re.compile(r"^-?\d+\.\d+")


def count(lines, column_name):
    """(matched, entries) per table over the columns named column_name, as make_report.py counts."""
    tally = {}
    for sec in SECTIONS[:-1]:
        head = header_of(lines, sec)
        cols = [i for i, h in enumerate(head) if h == column_name]
        for k, (line, s) in enumerate(zip(lines, section_of(lines))):
            if s != sec or not is_row(line):
                continue
            c = cells(line)
            if c == head or len(c) != len(head):
                continue
            if sec == "## The central finding":
                # entries at 1 % and 2 % where the paper has a ratio and granbend one too
                if c[1] not in ("1 %", "2 %") or not NUMBER.match(c[2]):
                    continue
            for i in cols:
                if not NUMBER.match(c[i]):
                    continue  # not run, all flagged, n/a
                a, b = tally.get(TABLE_NAMES[sec], (0, 0))
                tally[TABLE_NAMES[sec]] = (a + ("✓" in c[i]), b + 1)
    return tally


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    write = "--write" in sys.argv
    new_path = args[0]
    doc_path = args[1] if len(args) > 1 else "docs/reproduction.md"
    new = open(new_path).read().splitlines()
    doc = open(doc_path).read().splitlines()
    new_rows, doc_rows = table_rows(new), table_rows(doc)
    replaced = added = 0
    for k, i in new_rows.items():
        head = header_of(new, k[0])
        measured = [c for h, c in zip(head, cells(new[i])) if h in ("continued", "contact sums", "relaxed")]
        if measured and all(c == "not run" for c in measured):
            continue  # an ensemble NEW.md does not have: DOC.md keeps its row
        if k not in doc_rows:
            # A row DOC.md does not have yet (an ensemble run for the first time): after the last
            # row of its section's table.
            last = max(j for (sec, _), j in doc_rows.items() if sec == k[0])
            doc.insert(last + 1, new[i])
            print(f"+ {new[i]}")
            added += 1
            doc_rows = table_rows(doc)
            continue
        j = doc_rows[k]
        if doc[j] != new[i]:
            print(f"- {doc[j]}\n+ {new[i]}")
            doc[j] = new[i]
            replaced += 1
    t = count(doc, "continued")
    matched, total = sum(a for a, _ in t.values()), sum(b for _, b in t.values())
    tc = count(doc, "contact sums")
    cm, ct = sum(a for a, _ in tc.values()), sum(b for _, b in tc.values())
    order = ["T1", "T2", "T3", "T4", "ratios"]
    summary = ", ".join(f"{n}: {t[n][0]} of {t[n][1]}" for n in order if n in t)
    print(f"{replaced} rows replaced, {added} added; {matched} of {total} match ({summary}); contact sums {cm} of {ct}")
    for k, line in enumerate(doc):
        if line.startswith("**") and "entries match the paper**" in line:
            doc[k] = re.sub(r"^\*\*\d+ of \d+ entries", f"**{matched} of {total} entries", line)
        elif line.startswith("T1: ") and " of " in line:
            doc[k] = summary
        elif line.startswith("With the contact sums' moduli"):
            doc[k] = re.sub(r"\d+ of \d+ entries match", f"{cm} of {ct} entries match", line)
    if write:
        open(doc_path, "w").write("\n".join(doc) + "\n")


if __name__ == "__main__":
    main()
