"""Progress callbacks for ``Session.run(progress=...)`` and ``Session.advance(progress=...)``.

The session calls the callback with a dict after every chunk of steps: ``step``, ``strain``,
``stress_mpa``, ``broken_bonds``, ``max_strain`` and ``stage``.
"""

import sys


def print_progress(every=10):
    """A callback that prints a line to stderr every ``every`` calls."""
    count = [0]

    def callback(p):
        count[0] += 1
        if count[0] % every == 0:
            print(
                "step {step} | strain {strain:.5f} | stress {stress_mpa:.2f} MPa | "
                "broken {broken_bonds} | {stage}".format(
                    strain=p.get("strain", 0.0),
                    stress_mpa=p.get("stress_mpa", 0.0),
                    broken_bonds=p.get("broken_bonds", 0),
                    step=p["step"],
                    stage=p["stage"],
                ),
                file=sys.stderr,
            )

    return callback


def tqdm_progress(**kwargs):
    """A callback driving a tqdm bar over the test's strain (``pip install tqdm``).

    Close it with ``callback.close()`` when the run is done.
    """
    from tqdm.auto import tqdm

    bar = tqdm(total=1000, unit="‰", **kwargs)

    def callback(p):
        goal = p.get("max_strain") or 1.0
        done = int(1000 * min(max(p.get("strain", 0.0) / goal, 0.0), 1.0))
        bar.update(done - bar.n)
        bar.set_postfix(
            stress_mpa="{:.2f}".format(p.get("stress_mpa", 0.0)),
            broken=p.get("broken_bonds", 0),
        )

    callback.close = bar.close
    return callback
