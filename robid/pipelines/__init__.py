"""End-to-end identification pipelines on measured data (the EMPS benchmark)."""
