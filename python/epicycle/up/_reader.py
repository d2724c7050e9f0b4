"""Reading contingent PDDL files with UP's own `PDDLReader`.

unified-planning 1.3.0's reader builds a `ContingentProblem` (and accepts `:observe`,
`unknown`, `oneof` and `or` in `:init`) only when the domain declares the `:contingent`
requirement, which the CLG / Contingent-FF benchmark files do not. `read_contingent` adds
the requirement to the domain text in memory and otherwise leaves parsing to UP.
"""

from __future__ import annotations

import unified_planning as up
from unified_planning.io import PDDLReader

from ._compat import ContingentProblem
from . import _sexpr


def read_contingent(
    domain_file: str,
    problem_file: str,
    environment: up.environment.Environment | None = None,
) -> ContingentProblem:
    """Returns the `ContingentProblem` UP's `PDDLReader` reads from the two files.

    The domain is given the `:contingent` requirement first if it lacks it. Raises what
    `PDDLReader` raises for files it cannot parse (docs/unified-planning.md lists which
    benchmark families it reads).
    """
    with open(domain_file, encoding="utf-8") as f:
        domain_text = f.read()
    with open(problem_file, encoding="utf-8") as f:
        problem_text = f.read()
    problem = PDDLReader(environment).parse_problem_string(
        with_contingent_requirement(domain_text), problem_text
    )
    assert isinstance(problem, ContingentProblem)
    return problem


def with_contingent_requirement(domain_text: str) -> str:
    """Returns the domain text with `:contingent` among its requirements."""
    top = [n for n in _sexpr.parse(domain_text) if isinstance(n, _sexpr.SList)]
    define = next((n for n in top if n.head() == "define"), None)
    if define is None:
        return domain_text
    sections = [n for n in define.items if isinstance(n, _sexpr.SList)]
    requirements = next((n for n in sections if n.head() == ":requirements"), None)
    if requirements is not None:
        if any(
            isinstance(i, _sexpr.SAtom) and i.text.lower() == ":contingent"
            for i in requirements.items
        ):
            return domain_text
        at = requirements.items[0].end
        return domain_text[:at] + " :contingent" + domain_text[at:]
    name = next((n for n in sections if n.head() == "domain"), None)
    at = name.end if name is not None else define.items[0].end
    return domain_text[:at] + "\n  (:requirements :contingent)" + domain_text[at:]
