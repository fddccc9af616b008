"""The robot: kinematics, IK and collision of a dual-arm robot in its cell (pure).

| concept | module |
|---|---|
| the robot stages use: kinematics, IK per arm, collision checks | ``robot`` (:class:`Robot`) |
| the description: one URDF as published, edited by the config | ``cell`` |
| the reduced pinocchio model: arms, TCP frames, links | ``model`` |
| collision meshes of a URDF and their coal shapes | ``meshes`` |
| serial-chain FK, Jacobian, damped least squares (numba) | ``chain`` |
| batched IK per arm, seeded from a table | ``ik`` |
| parallel-jaw grippers as data; a robot's own hand as one | ``gripper``, ``hand`` |
| batched collision checks (pinocchio pools over coal): the scene, ``check`` | ``collision`` |
| the scene's core (finger, object joints), pair sets, pools; the table | ``collision_scene`` |
| a registered object's pools and broad phase (on the table or held) | ``collision_objects`` |
| coal pair by pair after the broad phase; two arms' combinations | ``collision_pairs`` |
| boxes that prove shapes apart before coal | ``broadphase`` |
| disabled collision pairs, made as MoveIt's assistant does | ``pairs`` |
| obstacles of a cell as plain data (boxes, cylinders, meshes) | ``obstacles`` |
| why nothing is feasible: dominant status and a hint | ``diagnose`` |
| coal's request settings; numba thread counts | ``gjk``, ``threads`` |
| rotation matrices to quaternions (numba) | ``rotation`` |
"""
