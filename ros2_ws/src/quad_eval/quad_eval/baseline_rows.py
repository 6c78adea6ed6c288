"""The rows of a before/after benchmark (bench/kernels.py, bench/ros_loop.py): every row is
measured in fresh processes alternating between a baseline checkout and this one
(quad_eval.checkout_env), the best of the repeats is kept per tree, and the table gives each row
its label, its target and both trees' values.

ROWS maps a row key to (label, target, 'max' | 'min'): whether the target is a maximum (a time:
lower is better) or a minimum (a rate: higher is better)."""


def best_of(rows: dict, a: dict | None, b: dict) -> dict:
    """Per row of B, the better of measurements A (None: no earlier one) and B."""
    if a is None:
        return b
    return {k: (min(a[k], b[k]) if rows[k][2] == "max" else max(a[k], b[k])) for k in b}


def rows_table(rows: dict, best: dict) -> dict:
    """{row key: {label, target, target_is, <tree>: its best value}} for the trees of BEST."""
    return {
        key: {
            "label": label,
            "target": target,
            "target_is": kind,
            **{name: best[name].get(key) for name in best},
        }
        for key, (label, target, kind) in rows.items()
    }
