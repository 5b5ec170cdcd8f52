"""apx.gridworld: the paper's grid world as a model."""
from . import _apx
from ._common import InputError, _translate
from ._models import Model, exact_text


def gridworld(rows=None, cols=None, obstacles=None, starts=None, goals=None, sensors=None, slip=None, detection=None,
              temperature=None, discount=None, stop=None, sweep_order=None, softmax_q="final-v", uniform_start=False,
              robot_lag=False):
    """The paper's grid world as `apx gridworld` builds it (docs/experiment.md), or a variant:
    every option left None is the paper's. Cells are (i, j) pairs. rows, cols: the grid (6 x 6);
    obstacles, goals: lists of cells; starts: [(cell, prior), ...], type 1 first, priors exact
    (Fraction, int, string; a float is its exact double) summing to 1; sensors: one list of cells
    per sensor; slip, detection: exact probabilities (1/10, 9/10); temperature, discount, stop:
    the robot's softmax temperature and value iteration's discount and stopping threshold
    (doubles: 0.01, 0.8, 0.01); sweep_order: the in-place sweep's cells (default the published
    code's). NOT the paper's model: softmax_q="last-sweep", uniform_start=True, robot_lag=True
    (the hypotheses of docs/experiment.md). Returns the Model."""
    def cells(v, what):
        if v is None:
            return None
        try:
            return [(int(i), int(j)) for i, j in v]
        except (TypeError, ValueError):
            raise InputError("%s: give a list of (i, j) cells, not %r" % (what, v)) from None

    if starts is not None:
        try:
            starts = [((int(c[0]), int(c[1])), exact_text(prior)) for c, prior in starts]
        except (TypeError, ValueError):
            raise InputError("starts: give [((i, j), prior), ...], not %r" % (starts,)) from None
    if sensors is not None:
        sensors = [cells(k, "sensors") for k in sensors]
    text = lambda x: None if x is None else exact_text(x)
    real = lambda x: None if x is None else float(x)
    model, _sweeps = _translate(_apx.gridworld, None if rows is None else int(rows), None if cols is None else int(cols),
                                cells(obstacles, "obstacles"), starts, cells(goals, "goals"), sensors, text(slip),
                                text(detection), real(temperature), real(discount), real(stop),
                                cells(sweep_order, "sweep_order"), str(softmax_q), bool(uniform_start), bool(robot_lag))
    return Model(model)
