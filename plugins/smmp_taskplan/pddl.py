"""Reading a user's PDDL through Unified Planning, with one-line errors.

Two adjustments happen before Unified Planning sees the text, both reported as notes:

* The UP PDDL grammar rejects the ``:derived-predicates`` requirement flag. When the domain
  defines no ``(:derived ...)`` rule the flag says nothing, so it is blanked out (replaced by
  spaces, so line and column numbers stay those of the user's file). A domain that really
  defines derived predicates is rejected with a clear error, because UP cannot read them.
* Nothing else is changed; the user's files are never written to.

Errors are raised as :class:`SmmpError` naming the file and line: ``<file>: line L, col C:
<what was expected>``.
"""

from __future__ import annotations

import re
from pathlib import Path

from smmp.errors import SmmpError
from smmp.limits import MAX_PDDL_DEPTH, paren_depth

_COMMENT = re.compile(r";[^\n]*")
_DERIVED_RULE = re.compile(r"\(\s*:derived\b", re.IGNORECASE)
_DERIVED_FLAG = re.compile(r":derived-predicates\b", re.IGNORECASE)
_UP_LOCATION = re.compile(r"line:? (\d+), col:? ?(\d+)")
_DOMAIN_NAME = re.compile(r"\(\s*define\s*\(\s*domain\s+([^\s()]+)\s*\)", re.IGNORECASE)
_PROBLEM_DOMAIN = re.compile(r"\(\s*:domain\s+([^\s()]+)\s*\)", re.IGNORECASE)
_TOKEN = re.compile(r"[()]|[^\s()]+")


def _read(path: Path, role: str) -> str:
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise SmmpError(f"{path}: {role} file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SmmpError(f"{path}: cannot read {role} file: {exc}") from None


def _without_comments(text: str) -> str:
    return _COMMENT.sub(lambda m: " " * len(m.group()), text)


def _blank_flag(text: str) -> tuple[str, bool]:
    """Blank every ``:derived-predicates`` outside comments; keep offsets."""
    clean = _without_comments(text)
    spans = [m.span() for m in _DERIVED_FLAG.finditer(clean)]
    if not spans:
        return text, False
    chars = list(text)
    for a, b in spans:
        chars[a:b] = " " * (b - a)
    return "".join(chars), True


def _line_of(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def prepare_texts(domain_path: Path, problem_path: Path) -> tuple[str, str, list[str]]:
    """The two files' text as UP will read it, and notes on what was adjusted."""
    domain = _read(domain_path, "domain")
    problem = _read(problem_path, "problem")
    for path, text in ((domain_path, domain), (problem_path, problem)):
        deepest = paren_depth(_without_comments(text))
        if deepest > MAX_PDDL_DEPTH:
            raise SmmpError(f"{path}: nested too deeply ({deepest} levels of parentheses; at most {MAX_PDDL_DEPTH})")
    _check_domain_name(domain_path, domain, problem_path, problem)
    notes: list[str] = []
    rule = _DERIVED_RULE.search(_without_comments(domain))
    if rule:
        raise SmmpError(
            f"{domain_path}: line {_line_of(domain, rule.start())}: derived predicates (:derived) "
            "are not supported by the Unified Planning PDDL reader")
    domain, d_changed = _blank_flag(domain)
    problem, p_changed = _blank_flag(problem)
    if d_changed or p_changed:
        which = " and ".join(n for n, c in (("domain", d_changed), ("problem", p_changed)) if c)
        notes.append(f"ignored the :derived-predicates requirement in the {which} "
                     "(no derived predicate is defined; the UP PDDL reader rejects the flag)")
    return domain, problem, notes


def _check_domain_name(domain_path: Path, domain: str, problem_path: Path, problem: str) -> None:
    """The problem's ``(:domain NAME)`` is the domain it is solved against (names compare
    case-insensitively, as PDDL's do)."""
    d = _DOMAIN_NAME.search(_without_comments(domain))
    p = _PROBLEM_DOMAIN.search(_without_comments(problem))
    if d is None:
        return  # not a domain: the reader says what is wrong with it
    if p is None:
        raise SmmpError(f"{problem_path}: no (:domain NAME): a problem must name the domain it is for "
                        f"({domain_path} defines '{d.group(1)}')")
    if p.group(1).lower() != d.group(1).lower():
        raise SmmpError(f"{problem_path}: line {_line_of(problem, p.start())}: (:domain {p.group(1)}) names another "
                        f"domain than {domain_path}, which defines '{d.group(1)}'")


def _sexpr(text: str) -> list:
    """``text`` (comments blanked, depth already bounded) as nested lists of lower-case atoms."""
    stack: list[list] = [[]]
    for tok in _TOKEN.findall(text):
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if len(stack) > 1:
                done = stack.pop()
                stack[-1].append(done)
        else:
            stack[-1].append(tok.lower())
    return stack[0]


def contradictory_init(problem_path: str | Path) -> str:
    """Why the problem's ``(:init ...)`` contradicts itself on its face (an atom stated both
    true and ``(not ...)``), or "" when it does not."""
    text = _without_comments(_read(Path(problem_path), "problem"))
    for top in _sexpr(text):
        for part in top if isinstance(top, list) else ():
            if isinstance(part, list) and part and part[0] == ":init":
                pos = {tuple(a) for a in part[1:] if isinstance(a, list) and a and a[0] != "not"
                       and all(isinstance(x, str) for x in a)}
                neg = {tuple(a[1]) for a in part[1:] if isinstance(a, list) and len(a) == 2 and a[0] == "not"
                       and isinstance(a[1], list) and all(isinstance(x, str) for x in a[1])}
                both = sorted(pos & neg)
                if both:
                    return f"the initial state states ({' '.join(both[0])}) both true and false"
    return ""


def unsolvable_on_its_face(problem) -> str:
    """Why the UP ``problem`` cannot be solved, seen without search: its goal simplifies to
    false, or it has no action and its goal does not hold initially; "" otherwise."""
    goal = problem.environment.expression_manager.And(problem.goals).simplify()
    if goal.is_false():
        return "the goal is contradictory (it simplifies to false)"
    if problem.actions:
        return ""
    try:
        from unified_planning.shortcuts import SequentialSimulator

        with SequentialSimulator(problem=problem) as sim:
            holds = sim.is_goal(sim.get_initial_state())
    except Exception:  # noqa: BLE001 - a kind the simulator cannot evaluate: leave it to the engine
        return ""
    return "" if holds else "there is no action and the goal does not hold in the initial state"


def _describe(exc: BaseException) -> tuple[str, int | None, int | None]:
    """(message, line, col) from a pyparsing or UP exception."""
    line = getattr(exc, "lineno", None)
    col = getattr(exc, "col", None)
    if line is not None and hasattr(exc, "msg"):  # pyparsing
        found = ""
        text = str(exc)
        m = re.search(r", found (.+?)\s+\(at char", text)
        if m:
            found = f", found {m.group(1)}"
        elif "end of text" in text:
            found = ", found end of text"
        return f"{exc.msg}{found}", int(line), int(col)
    text = " ".join(str(exc).split())
    m = _UP_LOCATION.search(text)
    if m:
        line, col = int(m.group(1)), int(m.group(2))
        text = re.sub(r"\s*(\.\s*)?(From|Error in expression from|Error from|found at)? ?line:? \d+.*$", "", text)
    text = re.sub(r"^\w+Error\(['\"](.*)['\"]\)$", r"\1", text)  # UP wraps its own errors
    text = re.sub(r"^Not able to handle: ", "unknown predicate or malformed expression: ", text)
    text = re.sub(r"^Found invalid expression: ", "unknown object, constant or parameter: ", text)
    text = re.sub(r"^Undefined name found: ", "undefined variable: ?", text)
    text = re.sub(r" Different elements of a problem can have the same name.*$", "", text)
    return text.rstrip(". ") or type(exc).__name__, line, col


def _locate_name(text: str, msg: str) -> int | None:
    """Line of the second mention of a doubly defined name (UP gives no location for it)."""
    m = re.match(r"Name (\S+) already defined", msg)
    if not m:
        return None
    hits = [h.start() for h in re.finditer(rf"(?<![\w?-]){re.escape(m.group(1))}(?![\w-])",
                                           _without_comments(text), re.IGNORECASE)]
    return _line_of(text, hits[1]) if len(hits) > 1 else (_line_of(text, hits[0]) if hits else None)


def _error(path: Path, exc: BaseException, text: str = "") -> SmmpError:
    msg, line, col = _describe(exc)
    if line is None:
        line = _locate_name(text, msg)
        if line is not None:
            return SmmpError(f"{path}: line {line}: {msg}")
    where = f"{path}: line {line}, col {col}" if line is not None else f"{path}"
    return SmmpError(f"{where}: {msg}")


def read_problem(domain_path: str | Path, problem_path: str | Path, environment=None):
    """Parse domain + problem into a ``unified_planning.model.Problem``.

    Returns ``(problem, notes)``. Raises :class:`SmmpError` with file and line on bad input.
    """
    from unified_planning.io import PDDLReader

    domain_path, problem_path = Path(domain_path), Path(problem_path)
    domain, problem, notes = prepare_texts(domain_path, problem_path)
    try:
        parsed = PDDLReader(environment).parse_problem_string(domain, problem)
    except RecursionError:
        raise SmmpError(f"{problem_path}: nested too deeply for the PDDL reader (with {domain_path})") from None
    except Exception as exc:  # noqa: BLE001 - UP raises many kinds; find which file is at fault
        try:
            PDDLReader(environment).parse_problem_string(domain, None)
        except Exception as dom_exc:  # noqa: BLE001
            raise _error(domain_path, dom_exc, domain) from None
        raise _error(problem_path, exc, problem) from None
    return parsed, notes
