"""The reasoner (the VLM seat): one interface for the method's four questions, three backends.

Kept import-free: ``omnimanip_cli.config`` imports ``reasoning.config`` and must not pull in the backends.
Public entry points: ``reasoning.decompose.plan_task``, ``reasoning.factory.make_reasoner``,
``reasoning.base.Reasoner`` and the request/answer types in ``reasoning.types``.
"""
