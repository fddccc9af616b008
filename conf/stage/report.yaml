# Tables I and II (reports/time_cost.md/.csv, reports/success.md), figures under
# reports/figures/ and reports/metrics.json, from every robot x object that has queries results.
name: report
dpi: 120
