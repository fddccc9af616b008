"""``view`` tool: an interactive 3-D replay of one plan's trajectory in the browser (viser).

``python -m pipeline stage=view robot=nextage object=ttube render.task_id=3 [render.port=8080]``
selects the plan like ``render`` and serves it on ``http://<render.host>:<render.port>``
(localhost by default; viser's web client ships in its wheel, nothing is fetched). A slider
scrubs through evenly timed states, *play* animates them; the start pose is red, the goal green.
It serves until interrupted, or for ``render.serve_s`` seconds. Colours: those of every figure
(:data:`pipeline.report.geometry.COLOURS`).
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from pipeline.config import Config
from pipeline.inputs.plan_view import load_plan
from pipeline.report.geometry import colour255
from pipeline.report.scene import PlanView, SceneModel, states_along

log = logging.getLogger(__name__)


def _wxyz(T: np.ndarray) -> np.ndarray:
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return np.array([w, x, y, z])


def serve(view: PlanView, host: str, port: int, n_states: int = 200, fps: float = 15.0) -> Any:
    """Start a viser server showing the plan; returns it (call ``.stop()`` to end). "play"
    shows ``fps`` states a second, in real time when the view has its plan's times (else
    ``n_states`` states in a pseudo-time)."""
    import viser

    server = viser.ViserServer(host=host, port=port, verbose=False)
    if view.duration_s:  # real time: fps states a second of the plan's execution
        n_states = max(2, int(np.ceil(view.duration_s * fps)) + 1)
    st = states_along(view.robot, view.traj, n_states, times=view.times)
    model: SceneModel = view.model
    traj = view.traj
    obj = model.object
    assert obj is not None  # load_plan gives the scene its object
    for key, T in view.ghosts.items():
        server.scene.add_mesh_simple(
            f"/{key}",
            obj.vertices,
            obj.faces,
            color=colour255(key),
            opacity=0.35,
            position=T[:3, 3],
            wxyz=_wxyz(T),
        )
    handles: dict[str, Any] = {}

    def show(k: int) -> None:
        for p in model.robot_parts(st.q[k], view.jaws(st.jaw[k])):
            if p.name not in handles:
                handles[p.name] = server.scene.add_mesh_simple(
                    f"/robot/{p.name}", p.mesh.vertices, p.mesh.faces, color=colour255(p.owner)
                )
            handles[p.name].position, handles[p.name].wxyz = p.world_T[:3, 3], _wxyz(p.world_T)
        T = st.world_T_obj[k]
        if "object" not in handles:
            handles["object"] = server.scene.add_mesh_simple(
                "/object", obj.vertices, obj.faces, color=colour255("object")
            )
        handles["object"].position, handles["object"].wxyz = T[:3, 3], _wxyz(T)
        i = int(st.row[k])
        info.content = (
            f"**{view.label}**  \nsegment {traj.segment[i]} / {traj.segment.max()}: "
            f"`{traj.kind[i]}` ({traj.arm[i]}), object held by {traj.attached[i]}"
        )

    info = server.gui.add_markdown("")
    slider = server.gui.add_slider("state", 0, len(st.q) - 1, 1, 0)
    play = server.gui.add_checkbox("play", False)
    slider.on_update(lambda _: show(int(slider.value)))
    show(0)

    def loop() -> None:
        while not stop.is_set():
            if play.value:
                slider.value = (int(slider.value) + 1) % len(st.q)  # type: ignore[misc]
            time.sleep(1.0 / fps)

    stop = threading.Event()
    threading.Thread(target=loop, daemon=True).start()
    original_stop = server.stop

    def stop_all() -> None:
        stop.set()
        original_stop()

    server.stop = stop_all  # type: ignore[method-assign]
    return server


def run(cfg: Config) -> None:
    view = load_plan(cfg)
    p = cfg.render
    server = serve(view, p.host, p.port, fps=p.fps)
    log.info("view: %s on http://%s:%d (Ctrl-C to stop)", view.label, p.host, p.port)
    try:
        if p.serve_s > 0:
            time.sleep(p.serve_s)
        else:
            while True:
                time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
