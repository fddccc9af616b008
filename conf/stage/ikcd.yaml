# IK at grasp, pre-grasp and lift for every arm x table pose x table-accessible grasp, with
# self / table / object / other-arm collision checks. Parameters: `ikcd:`; parallelism: `compute`.
name: ikcd
