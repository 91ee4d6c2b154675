"""Turn the original's harness output (markdown rows) into the JSON that neatm's calibration reads.

    python benchmarks/original/tables.py benchmarks/original/calib.txt "COMMAND" \
        > neatm/sim/data/original_calibration.json

Each row ``| label | mean [min, max] | fixed |`` becomes ``{"shuffled": {"mean", "min", "max"}, "fixed"}``
(a one-number cell has min = max = mean); pickup-probe lines are kept as parsed counts and steps.
A file named *behaviours* is Behaviours.java's output: one record per measurement and seed; one named
*ultrasonic* is UltrasonicWalls.java's: each case's pose and the three readings.
"""

import json
import re
import sys

_NUMBER = r"(-?\d+(?:\.\d+)?)"
_CELL = re.compile(rf"^{_NUMBER}(?: \[{_NUMBER}, {_NUMBER}\])?$")
_PROBE = re.compile(
    r"pickup probe, driving (\w+) into a small box face \((\w+)\): bound in (\d+) of (\d+) runs within "
    r"(\d+) steps, steps \[([^\]]*)\]; deepest penetration before binding (\S+)-(\S+) m"
)


def cell(text: str) -> dict:
    match = _CELL.match(text.strip())
    if not match:
        raise ValueError(f"not a figure: {text!r}")
    mean = float(match[1])
    low, high = (float(match[2]), float(match[3])) if match[2] else (mean, mean)
    return {"mean": mean, "min": low, "max": high}


def parse(lines) -> dict:
    rows, probes, notes = {}, [], []
    for line in lines:
        line = line.rstrip("\n")
        probe = _PROBE.search(line)
        if probe:
            steps = [float(s) for s in probe[6].split(",") if s.strip()]
            probes.append({
                "heading": probe[1], "order": probe[2], "bound": int(probe[3]), "runs": int(probe[4]),
                "within": int(probe[5]), "steps": steps,
                "deepest": [float(probe[7]), float(probe[8])],
            })  # fmt: skip
            continue
        parts = [p.strip() for p in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if len(parts) == 3 and not parts[1].startswith("---") and parts[0] != "figure":
            rows[parts[0]] = {"shuffled": cell(parts[1]), "fixed": cell(parts[2])["mean"]}
        elif line.strip() and not line.startswith("|"):
            notes.append(line.strip())
    return {"rows": rows, "probes": probes, "notes": notes}


def parse_behaviours(lines) -> dict:
    """Behaviours.java's lines: ``KIND [NAME...] seed N key value ...`` -> {KIND: {NAME: [{key: value}]}}."""
    out: dict = {}
    for line in lines:
        words = line.split()
        if not words or words[0] not in ("carrier", "wall", "approach", "episode"):
            continue
        at = words.index("seed")
        name = " ".join(words[1:at]) or "-"
        record = {"seed": int(words[at + 1])}
        for key, value in zip(words[at + 2 :: 2], words[at + 3 :: 2], strict=True):
            record[key] = float(value)
        out.setdefault(words[0], {}).setdefault(name, []).append(record)
    return out


def parse_ultrasonic(lines) -> dict:
    """UltrasonicWalls.java's lines: ``SET x y angle c s`` then (reading, distance, object) per sensor ->
    {SET: [[x, y, angle, reading 0, reading +90, reading -90], ...]} (the inputs as the floats printed,
    the readings as the doubles the original returned)."""
    out: dict = {"columns": ["x", "y", "angle", "us 0", "us +90", "us -90"]}
    for line in lines:
        words = line.split()
        if not words or words[0] not in ("along", "control"):
            continue
        if "moved" in words:
            raise ValueError(f"a case whose robot moved: {line!r}")
        row = [float(w) for w in words[1:4]] + [float(words[i]) for i in (6, 9, 12)]
        out.setdefault(words[0], []).append(row)
    return out


if __name__ == "__main__":
    with open(sys.argv[1]) as f:
        if "behaviours" in sys.argv[1]:
            table = parse_behaviours(f)
        elif "ultrasonic" in sys.argv[1]:
            table = parse_ultrasonic(f)
        else:
            table = parse(f)
    table = {"command": sys.argv[2], "source": sys.argv[1], **table}
    if "ultrasonic" in sys.argv[1]:  # one case a line
        text = json.dumps(table, separators=(",", ":"))
        print(text.replace("],[", "],\n[").replace(":[[", ":[\n[").replace(",\"", ",\n\""))
    else:
        json.dump(table, sys.stdout, indent=1)
        print()
