"""The vocabulary every layer shares: terms, the Plan IR, the knowledge base, clocks, trace events, errors.

Also the classes a program's beliefs, goals, actions and sensors are made of
(:mod:`.entities`), messages between agents as values (:mod:`.messages`), the
plain-text rendering of diagnostics (:mod:`.report`) and the total helpers
that describe a user's fault (:mod:`.faults`). Nothing here runs a program.
May import: the standard library only, and nothing else of ``profeta_lang``
(the import contracts in ``pyproject.toml`` hold it to that). The one call
that goes up is not an import: a finished DSL plan (``>>``) reaches the
Python front end through :func:`.entities.set_plan_builder`, which
:mod:`profeta_lang.python` installs.
"""
