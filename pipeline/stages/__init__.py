"""The pipeline's stages, one module each, exactly the stages of ``dvc.yaml``.

Each has a pure ``compute(arrays...) -> tables`` and a short ``run(cfg)`` that reads its inputs
through :mod:`pipeline.catalog` and :mod:`pipeline.inputs`, calls pure code and writes. Stages
never import each other (a test checks). The registry is :mod:`pipeline.registry`.
"""
