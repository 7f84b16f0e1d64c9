"""The paper's non-SMMP baselines BL1 and BL2 (Sec. "Comparisons with Baselines")."""
