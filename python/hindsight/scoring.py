"""Scoring, mining and comparing from Python: `hindsight score`, `mine`, `compare`.

Tables are :class:`Table` objects: dicts of equal-length 1-D NumPy columns
(``"scene"`` holds the scene ids as an object array), so that
``pandas.DataFrame(table)`` works where pandas is installed. The numbers are
the command-line tool's, bit for bit: the same C++ code computes them.
"""

from __future__ import annotations

import os
from typing import Iterable, Sequence, Union

from . import _hindsight

__all__ = [
    "Table",
    "score",
    "mine",
    "compare",
    "overlap",
    "read_scores",
    "read_steps",
    "write_scores",
    "write_steps",
    "scene_columns",
]

PathLike = Union[str, "os.PathLike[str]"]


class Table(dict):
    """A table: column name -> 1-D NumPy array, every column the same length.

    Attributes:
        params:  what the table was computed with (score tables: beta, min_k,
                 trfd_p, metrics, source, as in the score file's header).
        summary: what the computation did (score(): scenes, evaluations,
                 seconds, threads, precision; mine(): metric, column,
                 num_scored, aggregate), or an empty dict.
    """

    def __init__(self, columns=(), params=None, summary=None):
        super().__init__(columns)
        self.params = dict(params or {})
        self.summary = dict(summary or {})

    @property
    def num_rows(self) -> int:
        """The number of rows (0 for a table without columns)."""
        return len(next(iter(self.values()))) if self else 0

    def __repr__(self) -> str:
        names = ", ".join(self)
        return f"<hindsight.Table: {self.num_rows} rows x {len(self)} columns ({names})>"


def score(
    inputs,
    *,
    metrics: Union[str, Sequence[str]] = "grm,rm,ade,fde,trfd",
    beta: float = 1.0,
    min_k: int = 5,
    trfd_p: float = 0.2,
    precision: str = "float32",
    closed_loop: bool = False,
    threads: int = 0,
    steps: bool = False,
):
    """Scores scenes as ``hindsight score`` does (docs/method.md §1, §4.3).

    Args:
        inputs: a path of a store (.db) or of a JSON / JSON Lines file, a
            :class:`Store`, a :class:`Scene`, or a list of paths / stores or
            of scenes (not mixed). Scene ids must be unique across inputs.
        metrics: "grm,rm,ade,fde,trfd" (any subset, or "all"), or a list of
            names; ade also gives minADE_k, fde minFDE_k.
        beta: GRM's Luce-Shepard rationality (1 / reward units, >= 0).
        min_k: k of minADE_k / minFDE_k (>= 1).
        trfd_p: TRFD flags a replan when q > 1 - p (0 < p < 1).
        precision: rewards by the "float32" kernel (the default), in
            "float64" (the CLI's --exact) or by the slow float64 "reference".
        closed_loop: also the closed-loop columns (collision_cost, ...).
        threads: worker threads, 0 = all cores. The GIL is released while
            scoring; rows are in input order whatever the thread count.
        steps: also return the per-replan table.

    Returns:
        The per-scene :class:`Table` (``scene``, then ``replans``,
        ``grm_avg``, ``grm_wst``, ... as float64, NaN where a metric has no
        value), or ``(scenes, steps)`` when ``steps`` is true; the per-replan
        table has ``scene``, ``replan`` and ``step`` (int64), then ``grm``,
        ``rm``, ``r_exec``, ``r_best``, ``best``, ``ade``, ... as float64.

    Raises:
        InvalidInput: a bad option, or a log that breaks a rule.
        IoError: an input that cannot be opened or read.
    """
    columns, params, summary, step_columns = _hindsight._score(
        inputs, metrics, beta, min_k, trfd_p, precision, closed_loop, threads, steps
    )
    table = Table(columns, params, summary)
    if not steps:
        return table
    return table, Table(step_columns, params, summary)


def mine(table, metric: str = "grm", top: Union[float, int, str] = 0.2, aggregate: str = "mean"):
    """The failure set, as ``hindsight mine``: the scenes with the highest score.

    Args:
        table: a score table (score(), read_scores(), or any dict / DataFrame
            with a ``scene`` column and the metric's column).
        metric: grm, rm, ade, fde, minade, minfde or trfd.
        top: a fraction in (0, 1) of the scored scenes (ceil(F x N)), or an
            integer count N >= 1 (a string is read as --top reads it).
        aggregate: "mean" ranks by ``<metric>_avg`` (AvgReg), "worst" by
            ``<metric>_wst`` (WstReg); TRFD always ranks by ``trfd_maxq``.

    Returns:
        A :class:`Table` in rank order with ``rank`` (1 = highest), ``scene``,
        ``index`` (the row in ``table``) and ``score``; its ``summary`` holds
        the ranking ``column`` and ``num_scored`` (scenes with a value: NaN
        scores are never mined). Ties go to the lower scene id.
    """
    columns, summary = _hindsight._mine(table, metric, top, aggregate)
    return Table(columns, getattr(table, "params", None), summary)


def compare(
    table,
    metrics: Union[None, str, Sequence[str]] = None,
    top: Union[float, int, str] = 0.2,
    aggregate: str = "mean",
    only: Iterable[str] = (),
) -> dict:
    """Compares metrics, as ``hindsight compare``.

    Args:
        table: a score table.
        metrics: which metrics (default: every one the table has, of grm, rm,
            ade, fde, minade, minfde, trfd).
        top, aggregate: as for mine(); TRFD's failure set is the scenes it
            flags (it labels, it does not rank).
        only: specs "A-B[-C...]": the scenes in A's failure set and in none
            of the others' (e.g. "grm-rm", "ade-grm-rm").

    Returns:
        ``{"metrics": [names], "sets": {name: scene ids}, "overlap": [n, n]
        array with |row ∩ col| / |row| (NaN for an empty row set),
        "spearman": [n, n] rank correlations of the ranking columns,
        "only": {spec: scene ids}}``.
    """
    return _hindsight._compare(table, metrics, top, aggregate, list(only))


def overlap(a: Iterable, b: Iterable) -> float:
    """|A ∩ B| / |A| of two failure sets (scene ids or indices; duplicates count once).

    NaN when A is empty. Not symmetric when |A| != |B|.
    """
    ids: dict = {}
    ia = [ids.setdefault(x, len(ids)) for x in a]
    ib = [ids.setdefault(x, len(ids)) for x in b]
    return _hindsight._overlap(ia, ib)


def read_scores(path: PathLike) -> Table:
    """Reads a score table (``hindsight.scores/1``, .csv or .json) that ``hindsight score --out`` wrote."""
    columns, params = _hindsight._read_scores(path)
    return Table(columns, params)


def read_steps(path: PathLike) -> Table:
    """Reads a per-replan table (``hindsight.steps/1``) that ``hindsight score --steps`` wrote."""
    columns, params = _hindsight._read_steps(path)
    return Table(columns, params)


def write_scores(table, path: PathLike) -> None:
    """Writes a score table as ``hindsight score --out`` does (.csv or .json by extension).

    Its ``params`` (if any) go into the header; every column but ``scene``
    must be numeric.
    """
    _hindsight._write_scores(table, path)


def write_steps(table, path: PathLike) -> None:
    """Writes a per-replan table as ``hindsight score --steps`` does (.csv or .json)."""
    _hindsight._write_steps(table, path)


def scene_columns(metrics: Union[str, Sequence[str]] = "grm,rm,ade,fde,trfd", closed_loop: bool = False):
    """The per-scene columns score() returns for these metrics, after ``scene``."""
    return _hindsight._scene_columns(metrics, closed_loop)
