"""The paper's published experimental results (Tables 2–3), beside its parameters (Table 1,
``parameters.py``): what the paper comparison and comparison studies print next to the model."""

__all__ = ["PAPER_TABLES"]

#: paper Tables 2–3 (experimental): (peak, RMSE) in N per controller and disturbance
PAPER_TABLES = {
    ("pi", "step"): (2372.5, 852.83),
    ("pi", "random"): (2452.6, 956.67),
    ("abc", "step"): (1934.6, 637.60),
    ("abc", "random"): (2031.6, 757.62),
    ("rasmc", "step"): (1623.5, 468.53),
    ("rasmc", "random"): (1816.5, 508.93),
}
