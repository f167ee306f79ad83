"""config/README.md from the schema (descriptions, ranges) and config/config.yaml (the values):
`python -m chuteflow config-doc > config/README.md`; tests/test_config.py keeps it current."""
from __future__ import annotations

import json
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[3]
SCHEMA = ROOT / "config" / "schema" / "config.schema.yaml"
CONFIG = ROOT / "config" / "config.yaml"
_MISSING = object()

HEADER = """# Configuration

Generated from `config/schema/config.schema.yaml` (meaning, type, range) and
`config/config.yaml` (the full reproduction's values, which are the defaults: a `--configfile`
is merged over it) by `python -m chuteflow config-doc > config/README.md`; do not edit by hand.
`config/smoke.yaml` is the 2-core CI smoke configuration (tiny bins, short windows).

Units: lengths in mean grain diameters d (2.5 mm in the experiment), times in sqrt(d/g),
speeds in sqrt(g d), angles in degrees. Keys that matter most for cost and accuracy:
`scenes.widths` and `scenes.seeds` (how much runs), `simulate.numerics.dt`,
`simulate.plate_speed`, `simulate.measure_windows` and `simulate.window_travel` (cost against
statistics), `pack.margin_widths` (column height against end effects); README.md, "Speed
against accuracy", measures each.
"""


def iter_keys(node: dict, defs: dict, path: tuple[str, ...] = (), optional: bool = False):
    """(path, schema node, optional) of every key, depth first, $refs resolved; optional:
    the key (or a section above it) may be left out."""
    for key, sub in node.get("properties", {}).items():
        if "$ref" in sub:
            sub = {**defs[sub["$ref"].rsplit("/", 1)[-1]], **sub}
        opt = optional or key not in node.get("required", [])
        yield path + (key,), sub, opt
        if sub.get("type") == "object":
            yield from iter_keys(sub, defs, path + (key,), opt)
        items = sub.get("items", {})
        if sub.get("type") == "array" and items.get("type") == "object":
            yield from iter_keys(items, defs, path + (key, "[]"), opt)


def _range(s: dict) -> str:
    t = s.get("type", "")
    if t == "array":
        inner = _range(s.get("items", {}))
        return f"list of {inner}" if inner else "list"
    if isinstance(t, list):  # e.g. [integer, "null"]
        t = " or ".join(t)
    out = [f"one of {', '.join(map(str, s['enum']))}" if "enum" in s else t]
    for k, op in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="),
                  ("exclusiveMaximum", "<")):
        if k in s:
            out.append(f"{op} {s[k]:g}")
    return " ".join(out)


def _value(cfg, path):
    for k in path:
        if k == "[]" or not isinstance(cfg, dict) or k not in cfg:
            return _MISSING
        cfg = cfg[k]
    return cfg


def markdown(schema_path: Path = SCHEMA, config_path: Path = CONFIG) -> str:
    schema = yaml.safe_load(schema_path.read_text())
    cfg = yaml.safe_load(config_path.read_text())
    lines = [HEADER]
    for path, s, optional in iter_keys(schema, schema.get("$defs", {})):
        if len(path) == 1:
            lines += ["", f"## `{path[0]}`", "", s.get("description", ""), "",
                      "| key | type, range | value in config.yaml | meaning |", "|---|---|---|---|"]
            continue
        if s.get("type") == "object" and "properties" in s and path[-1] != "[]":
            value = "(section)"
        else:
            v = _value(cfg, path)
            if v is _MISSING:
                v = s.get("default", _MISSING)
                value = "—" if v is _MISSING else f"default `{json.dumps(v)}`"
            else:
                text = json.dumps(v)
                value = f"`{text}`" if len(text) <= 40 else f"({len(v)} entries)"
        desc = s.get("description", "").replace("|", "\\|")
        key = ".".join(path[1:]).replace(".[].", "[].")
        kind = _range(s) + (", optional" if optional and len(path) > 1 else "")
        lines.append(f"| `{key}` | {kind} | {value} | {desc} |")
    return "\n".join(lines) + "\n"
