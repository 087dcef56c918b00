"""The offline, deterministic reasoner: a task grammar and an object vocabulary (``reasoning/data``)."""
