"""hindsight: which prediction errors hurt the robot (regret metrics, CoRL 2024).

The Python face of the C++ library (docs/python.md):

* logs: :class:`Store` (a ``.db`` store), :func:`read` (stores and JSON /
  JSON Lines files), :class:`Scene` with zero-copy NumPy views of its arrays,
  :meth:`Scene.from_dict` (a log built from NumPy arrays, checked like
  ``hindsight import``), :func:`write`;
* scoring: :func:`score` (``hindsight score``), :func:`mine`,
  :func:`compare`, :func:`read_scores` / :func:`write_scores`;
* the bare metrics over arrays: :func:`grm`, :func:`rm`, :func:`regret`,
  :func:`choice_probabilities`, :func:`ade`, :func:`fde`, :func:`min_ade`,
  :func:`min_fde`, :func:`displacement`, :func:`trfd`, :func:`overlap`,
  :func:`spearman`;
* errors: :class:`InvalidInput` (a ValueError with ``.field``),
  :class:`IoError` (an OSError), :class:`Unavailable`, base :class:`Error`.

Units: metres, radians, metres per second, seconds; rewards in reward units.
"""

from .errors import Error, InvalidInput, IoError, Unavailable  # noqa: I001 (before _hindsight)
from . import _hindsight
from ._hindsight import (
    POINT_COLUMNS,
    STATE_COLUMNS,
    Agent,
    Lane,
    Map,
    Prediction,
    Replan,
    Reward,
    Scene,
    Store,
    __version__,
    ade,
    choice_probabilities,
    displacement,
    fde,
    grm,
    min_ade,
    min_fde,
    read,
    regret,
    rm,
    spearman,
    trfd,
    write,
)
from .scoring import (
    Table,
    compare,
    mine,
    overlap,
    read_scores,
    read_steps,
    scene_columns,
    score,
    write_scores,
    write_steps,
)

__all__ = [
    "Error",
    "InvalidInput",
    "IoError",
    "Unavailable",
    "POINT_COLUMNS",
    "STATE_COLUMNS",
    "Agent",
    "Lane",
    "Map",
    "Prediction",
    "Replan",
    "Reward",
    "Scene",
    "Store",
    "Table",
    "__version__",
    "ade",
    "choice_probabilities",
    "compare",
    "displacement",
    "fde",
    "grm",
    "min_ade",
    "min_fde",
    "mine",
    "overlap",
    "read",
    "read_scores",
    "read_steps",
    "regret",
    "rm",
    "scene_columns",
    "score",
    "spearman",
    "trfd",
    "write",
    "write_scores",
    "write_steps",
]

del _hindsight
