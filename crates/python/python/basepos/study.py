"""Layout studies (docs/python.md, "Studies"): variants of a booth file planned with any
executor, one plain row each.

``grid(booth_file, vary={...})`` writes a booth file per combination of the values to vary
(rail offsets and heights, robot counts, the works to paint) and returns them as plain dicts;
``run(variants, executor=...)`` plans each with :func:`basepos.booth` through ``executor.map``
(the builtin ``map`` by default, a ``concurrent.futures`` executor, or Ray's
``ray.util.multiprocessing.Pool``) and returns a row per variant, in order. A variant that
fails gets its error in its row and the study goes on. Variants travel as file paths, never as
pickled plans; on a cluster they must lie on storage every node reads.
"""

import csv
import itertools
import os
import re
import tempfile
import time
from typing import Any, Callable, Dict, Iterable, Iterator, List, Optional, Sequence

#: What :func:`grid` can vary, and what each value means.
PARAMETERS = {
    "rail_offset_mm": "every rail's distance from the booth's x axis (|y|, its side kept), mm",
    "rail_height_mm": "every rail's height (z of both ends), mm",
    "robots": "how many robots, the first ones of the file",
    "works": "a name of the `works` mapping: the path files that replace the file's [[work]]",
}

#: A row's columns, in order (the varied parameters come first).
COLUMNS = ["variant", "feasible", "cycle_s", "lower_bound_s", "stations",
           "min_robot_distance_mm", "interlocks", "unassigned_poses", "seconds", "error"]

_RAIL = re.compile(r'(candidates\s*=\s*")rail:([^"]*)(")')
_QUOTED = re.compile(r'"([^"\n]+)"')


def _absolute(text: str, folder: str) -> str:
    """`text` with each quoted relative path that names a file of `folder` made absolute."""
    def absolute(m: "re.Match[str]") -> str:
        path = m.group(1)
        full = os.path.join(folder, path)
        if os.path.isabs(path) or not os.path.exists(full):
            return m.group(0)
        return '"' + os.path.abspath(full).replace("\\", "\\\\") + '"'
    return _QUOTED.sub(absolute, text)


def _rails(text: str, offset: Optional[float], height: Optional[float]) -> str:
    """`text` with every rail moved to `offset` from the x axis and to `height`."""
    def moved(m: "re.Match[str]") -> str:
        v = [float(x) for x in m.group(2).split(",")]
        if len(v) != 7:
            raise ValueError(f"rail:{m.group(2)}: not X1,Y1,Z1,X2,Y2,Z2,STEP_MM")
        for y in (1, 4):
            if offset is not None:
                v[y] = offset if v[y] >= 0 else -offset
            if height is not None:
                v[y + 1] = height
        return m.group(1) + "rail:" + ",".join(f"{x:g}" for x in v) + m.group(3)
    return _RAIL.sub(moved, text)


def _sections(text: str) -> List[str]:
    """`text` cut before each table header (`[cell]`, `[[robot]]` ...): the top-level keys
    first, then a section per table."""
    return re.split(r"(?m)^(?=\[)", text)


def _robots(text: str, count: Optional[int]) -> str:
    """`text` with its first `count` [[robot]] tables only."""
    if count is None:
        return text
    parts = _sections(text)
    robots = [k for k, p in enumerate(parts) if p.startswith("[[robot]]")]
    if not 1 <= count <= len(robots):
        raise ValueError(f"robots={count}: the booth file has {len(robots)} robots")
    dropped = set(robots[count:])
    return "".join(p for k, p in enumerate(parts) if k not in dropped)


def _works(text: str, paths: Optional[Sequence[str]]) -> str:
    """`text` with its [[work]] tables replaced by one per path of `paths`."""
    if paths is None:
        return text
    kept = [p for p in _sections(text) if not p.startswith("[[work]]")]
    works = "".join(f'[[work]]\npath = "{os.path.abspath(p)}"\n\n' for p in paths)
    cell = [k for k, p in enumerate(kept) if p.startswith("[cell]")]
    at = cell[0] if cell else len(kept)
    return "".join(kept[:at]) + works + "".join(kept[at:])


def grid(booth_file: "os.PathLike[str] | str", vary: Dict[str, Sequence[Any]], *,
         works: Optional[Dict[str, Sequence[str]]] = None,
         out_dir: Optional[str] = None) -> List[Dict[str, Any]]:
    """Every combination of the values of `vary` (keys of :data:`PARAMETERS`) as a booth file
    in `out_dir` (a new temporary folder by default): a list of dicts with ``variant`` (its
    name), ``file`` (its path) and ``params`` (the values). ``works`` maps the names that
    ``vary["works"]`` takes to lists of path files."""
    unknown = sorted(set(vary) - set(PARAMETERS))
    if unknown:
        raise ValueError(f"vary: unknown parameter {unknown[0]!r}; known: {', '.join(PARAMETERS)}")
    for name in vary.get("works", []):
        if works is None or name not in works:
            raise ValueError(f"vary works={name!r}: give works={{{name!r}: [path files]}}")
    source = os.fspath(booth_file)
    with open(source, encoding="utf-8") as f:
        text = _absolute(f.read(), os.path.dirname(os.path.abspath(source)))
    folder = out_dir or tempfile.mkdtemp(prefix="basepos-study-")
    os.makedirs(folder, exist_ok=True)
    keys = list(vary)
    out = []
    for k, values in enumerate(itertools.product(*(vary[key] for key in keys))):
        params = dict(zip(keys, values))
        variant = _rails(text, params.get("rail_offset_mm"), params.get("rail_height_mm"))
        variant = _robots(variant, params.get("robots"))
        chosen = params.get("works")
        variant = _works(variant, None if chosen is None else works[chosen])  # type: ignore[index]
        name = ",".join(f"{key}={params[key]}" for key in keys) or "as given"
        path = os.path.join(folder, f"variant_{k:04}.toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(f"# {name}\n" + variant)
        out.append({"variant": name, "file": path, "params": params})
    return out


def plan_variant(variant: Dict[str, Any]) -> Dict[str, Any]:
    """One variant planned: its row (see :data:`COLUMNS`), its error in ``error`` if it fails.
    A top-level function, so that process pools and Ray can send it to their workers."""
    import basepos

    row: Dict[str, Any] = {**variant["params"], "variant": variant["variant"]}
    row.update({c: None for c in COLUMNS if c not in row})
    started = time.perf_counter()
    try:
        answer = basepos.booth(variant["file"])
    except Exception as e:  # noqa: BLE001 - the row reports any failure, the study goes on
        row.update(feasible=False, error=f"{type(e).__name__}: {e}")
    else:
        unassigned = sum(len(u["poses"]) for u in answer["unassigned"])
        row.update(
            feasible=unassigned == 0,
            cycle_s=answer["cycle_s"],
            lower_bound_s=answer["lower_bound_s"],
            stations=sum(len(r["stations"]) for r in answer["robots"]),
            min_robot_distance_mm=answer["min_robot_distance_mm"],
            interlocks=len(answer["interlocks"]),
            unassigned_poses=unassigned,
            error="",
        )
    row["seconds"] = time.perf_counter() - started
    return row


def run(variants: Iterable[Dict[str, Any]], executor: Any = None) -> List[Dict[str, Any]]:
    """Plans every variant with ``executor.map`` (the builtin ``map`` when None), rows in the
    variants' order."""
    mapper: Callable[..., Iterator[Dict[str, Any]]] = map if executor is None else executor.map
    return list(mapper(plan_variant, list(variants)))


def table(rows: List[Dict[str, Any]]) -> Any:
    """The rows as a pandas DataFrame (pandas must be installed: ``basepos[table]``)."""
    import pandas  # type: ignore[import-untyped,unused-ignore]

    return pandas.DataFrame(rows)


def write(rows: List[Dict[str, Any]], path: "os.PathLike[str] | str") -> None:
    """Writes the rows to `path`: Parquet for ``.parquet`` (pyarrow), else CSV."""
    path = os.fspath(path)
    if path.endswith(".parquet"):
        import pyarrow  # type: ignore[import-not-found,import-untyped,unused-ignore]
        import pyarrow.parquet  # type: ignore[import-not-found,import-untyped,unused-ignore]

        pyarrow.parquet.write_table(pyarrow.Table.from_pylist(rows), path)
        return
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="", encoding="utf-8") as f:
        out = csv.DictWriter(f, fieldnames=columns)
        out.writeheader()
        out.writerows(rows)
