# Table II of the empty table and of each scene side by side: <reports>/cells.md, cells.json,
# figures/cells.png, from each cell's table2.json (stage=report, with scene= for a scene).
name: cells_report
cells: []  # in order, `empty` and scene keys; [] = `empty` and every scenes/<key>/ report found
