"""Regrasp planning on graphs (pure): the paper's Sections III-IV.

=============================================  ===========================================
paper                                          module
=============================================  ===========================================
node and edge kinds, planner inputs            :mod:`~pipeline.regrasp.kinds`
the super regrasp graph (compact, hub nodes)   :mod:`~pipeline.regrasp.super_graph`
its contraction for fast search                :mod:`~pipeline.regrasp.search_graph`
the five connections, Dijkstra, conditions     :mod:`~pipeline.regrasp.search`
Alg. 1's blacklist: the exact transitions a    :mod:`~pipeline.regrasp.blacklist`
failed motion removes, honoured in the search
partial graphs G_i / G_g of a task, query      :mod:`~pipeline.regrasp.task_graphs`
a path as pick / transfer / regrasp / place    :mod:`~pipeline.regrasp.steps`
=============================================  ===========================================

Searching a task's graphs, Alg. 1 and the rest of the online phase: :mod:`pipeline.online`.
"""

from pipeline.regrasp.kinds import EdgeKind, GraphConfig, Grips, HandoverPairs, NodeKind
from pipeline.regrasp.search import CONDITIONS, PlanResult, Query, build_search_graphs, plan
from pipeline.regrasp.search_graph import SearchGraph, contract
from pipeline.regrasp.steps import Step, format_plan, path_steps
from pipeline.regrasp.super_graph import SuperGraph, build_super_graph
from pipeline.regrasp.task_graphs import PartialGraph, TaskPose, partial_graph, partial_graphs

__all__ = [
    "CONDITIONS",
    "EdgeKind",
    "GraphConfig",
    "Grips",
    "HandoverPairs",
    "NodeKind",
    "PartialGraph",
    "PlanResult",
    "Query",
    "SearchGraph",
    "Step",
    "SuperGraph",
    "TaskPose",
    "build_search_graphs",
    "build_super_graph",
    "contract",
    "format_plan",
    "partial_graph",
    "partial_graphs",
    "path_steps",
    "plan",
]
