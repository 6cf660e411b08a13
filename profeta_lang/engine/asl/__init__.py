"""The Jason agent: AgentSpeak as Jason 3.3 runs it, on this project's clock, messages and trace.

:mod:`.terms` holds Jason's terms and their unification, :mod:`.program` an
agent's source as the ``.asl`` front end (:mod:`profeta_lang.asl`) reads it.
"""
