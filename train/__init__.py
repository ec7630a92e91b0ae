"""Training, experiments and reports (SB3 policies, sweeps, thesis tables)."""
