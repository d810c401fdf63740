"""Embedding Temporal Logic from Python.

Compile a spec, run a monitor over numpy frames, or evaluate the reference
semantics — the same Rust code as the ``etlc`` command line, so the values are
``etlc run``'s bit for bit::

    import numpy as np, etl
    table = etl.compile("input x: f32\\nspec s = G[0, 2] (x > 0)")
    etl.Monitor(table).run(np.array([1.0, 2.0, -1.0, 3.0], dtype=np.float32))
    # {'s': array([-1., -1., -1.,  3.], dtype=float32)}

Errors are exceptions: ``SpecError`` (the rendered diagnostic), ``TableError``,
``FrameError`` (a rejected frame, counted in ``Monitor.stats``).
"""

from ._etl import (
    FrameError,
    Monitor,
    SpecError,
    Table,
    TableError,
    Verdict,
    calibrate,
    compile,
    evaluate,
    explain,
)

__all__ = [
    "FrameError",
    "Monitor",
    "SpecError",
    "Table",
    "TableError",
    "Verdict",
    "calibrate",
    "compile",
    "evaluate",
    "explain",
]
