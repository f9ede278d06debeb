"""Stage 3: structural analysis by bipartite matching.

Equations are matched to unknowns (a variable and its derivatives count as one
unknown here).  Without a perfect matching the Dulmage-Mendelsohn decomposition
names the part that is over-determined (more equations than unknowns: two
drives on one flange, a redundant constraint) and the part that is
under-determined (unknowns that nothing fixes), by component and variable.
"""

from __future__ import annotations

from ..symbols import DerSym, VarSym, path_of
from ..errors import OverDeterminedError, SingularError, UnderDeterminedError


def maximum_matching(adj: list[list[int]], n_var: int, order=None):
    """Maximum bipartite matching, equations (rows of ``adj``) to variables.

    Iterative augmenting paths (no recursion, safe for long chains).  Returns
    ``(match_eq, match_var)`` with -1 for unmatched.
    """
    n_eq = len(adj)
    match_eq = [-1] * n_eq
    match_var = [-1] * n_var
    # greedy start
    for e in range(n_eq):
        for v in adj[e]:
            if match_var[v] == -1:
                match_eq[e], match_var[v] = v, e
                break
    seen = [0] * n_var
    stamp = 0
    for e0 in (order if order is not None else range(n_eq)):
        if match_eq[e0] != -1:
            continue
        stamp += 1
        augment_path(e0, adj, match_eq, match_var, seen, stamp)
    return match_eq, match_var


def bipartite_matching(adj, n_var: int):
    """A maximum matching of equations to variables by scipy's Hopcroft-Karp
    (``scipy.sparse.csgraph.maximum_bipartite_matching``), for callers that need
    the matching only; Pantelides (index.py) and the initial-value matching keep
    :func:`augment_path`, whose search state they extend.  ``(match_eq,
    match_var)`` with -1 for unmatched."""
    import numpy as np
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import maximum_bipartite_matching
    n_eq = len(adj)
    if n_eq == 0 or n_var == 0:
        return [-1] * n_eq, [-1] * n_var
    rows = [e for e, row in enumerate(adj) for _ in row]
    cols = [v for row in adj for v in row]
    graph = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n_eq, n_var))
    match_eq = [int(v) for v in maximum_bipartite_matching(graph, perm_type="column")]
    match_var = [-1] * n_var
    for e, v in enumerate(match_eq):
        if v >= 0:
            match_var[v] = e
    return match_eq, match_var


def augment_path(e0, adj, match_eq, match_var, seen, stamp, allowed=None,
                 visited_eqs=None, visited_vars=None) -> bool:
    """Search an augmenting path from equation ``e0``; apply it if found.

    ``allowed(v)`` restricts the variables that may be used (Pantelides uses
    only highest derivatives).  Visited equations and variables are collected in
    the given sets (the "coloured" nodes of Pantelides' algorithm).
    """
    stack = [(e0, iter(adj[e0]))]
    chosen: list[int] = []
    if visited_eqs is not None:
        visited_eqs.add(e0)
    while stack:
        e, it = stack[-1]
        pushed = False
        for v in it:
            if seen[v] == stamp or (allowed is not None and not allowed(v)):
                continue
            seen[v] = stamp
            if visited_vars is not None:
                visited_vars.add(v)
            if match_var[v] == -1:
                chosen.append(v)
                for (eq, _), var in zip(stack, chosen):
                    match_eq[eq] = var
                    match_var[var] = eq
                return True
            nxt = match_var[v]
            chosen.append(v)
            stack.append((nxt, iter(adj[nxt])))
            if visited_eqs is not None:
                visited_eqs.add(nxt)
            pushed = True
            break
        if not pushed:
            stack.pop()
            if chosen:
                chosen.pop()
    return False


def base_of(sym):
    return sym.base if isinstance(sym, DerSym) else sym


def check_structure(equations, unknowns, context: str = ""):
    """Raise a :class:`StructuralError` unless every equation and unknown can be paired.

    ``equations`` are :class:`~vibrolib.assembly.flatten.Equation` objects,
    ``unknowns`` the base variables still unknown.  Returns the matching
    ``(match_eq, match_var, var_index)``.
    """
    var_index = {v: i for i, v in enumerate(unknowns)}
    adj = []
    for eq in equations:
        row = sorted({var_index[base_of(s)] for s in eq.expr.free_symbols
                      if isinstance(s, (VarSym, DerSym)) and base_of(s) in var_index})
        adj.append(row)
    match_eq, match_var = maximum_matching(adj, len(unknowns))
    free_eqs = [e for e, v in enumerate(match_eq) if v == -1]
    free_vars = [v for v, e in enumerate(match_var) if e == -1]
    if not free_eqs and not free_vars:
        return match_eq, match_var, var_index
    where = f" (in {context})" if context else ""
    parts = []
    over_eqs, over_vars = _alternating(free_eqs, adj, match_var, from_eqs=True)
    var_eqs = [[] for _ in unknowns]
    for e, row in enumerate(adj):
        for v in row:
            var_eqs[v].append(e)
    under_vars, under_eqs = _alternating(free_vars, var_eqs, match_eq, from_eqs=False)
    if over_eqs:
        parts.append(_describe_over(over_eqs, over_vars, equations, unknowns))
    if under_vars:
        parts.append(_describe_under(under_vars, unknowns, equations, under_eqs))
    n_e, n_v = len(equations), len(unknowns)
    if free_eqs and not free_vars:
        cls, head = OverDeterminedError, (f"Over-determined network{where}: {n_e} equations "
                                          f"for {n_v} unknowns.")
    elif free_vars and not free_eqs:
        cls, head = UnderDeterminedError, (f"Under-determined network{where}: {n_v} unknowns "
                                           f"but only {n_e} equations.")
    else:
        cls, head = SingularError, (f"Structurally singular network{where}: {n_e} equations "
                                    f"and {n_v} unknowns, but some equations constrain the "
                                    "same unknowns while others are left free.")
    raise cls(head + "\n" + "\n".join(parts))


def _alternating(start, adj, match_other, from_eqs):
    """Nodes reachable by alternating paths from unmatched ``start`` nodes."""
    seen_a, seen_b = set(start), set()
    queue = list(start)
    while queue:
        a = queue.pop()
        for b in adj[a]:
            if b in seen_b:
                continue
            seen_b.add(b)
            nxt = match_other[b]
            if nxt != -1 and nxt not in seen_a:
                seen_a.add(nxt)
                queue.append(nxt)
    return sorted(seen_a), sorted(seen_b)


def _components_of(origins):
    out = []
    for o in origins:
        comp = o.component
        label = comp.describe() if hasattr(comp, "describe") else str(comp)
        if label not in out:
            out.append(label)
    return out


def _describe_over(eq_ids, var_ids, equations, unknowns) -> str:
    names = ", ".join(path_of(unknowns[v]) for v in var_ids) or "nothing"
    lines = [f"- {len(eq_ids)} equations constrain only {len(var_ids)} unknowns ({names}); "
             "these equations conflict or are redundant:"]
    comps = []
    for e in eq_ids[:12]:
        lines.append(f"    {equations[e].describe()}")
        comps += [c for c in _components_of(equations[e].origins) if c not in comps]
    if len(eq_ids) > 12:
        lines.append(f"    ... and {len(eq_ids) - 12} more")
    lines.append("  Components involved: " + ", ".join(comps) + ". Remove one of the "
                 "constraints (for example a second drive or Fixed on the same flange), or "
                 "join them through a compliant element such as a Spring.")
    return "\n".join(lines)


def _describe_under(var_ids, unknowns, equations, eq_ids) -> str:
    comps = []
    for v in var_ids:
        owner = getattr(unknowns[v], "owner", None)
        if owner is not None and owner.describe() not in comps:
            comps.append(owner.describe())
    names = ", ".join(path_of(unknowns[v]) for v in var_ids[:20])
    more = f" and {len(var_ids) - 20} more" if len(var_ids) > 20 else ""
    return (f"- {len(var_ids)} unknowns are not fixed by the {len(eq_ids)} equations that "
            f"contain them: {names}{more} (components: {', '.join(comps)}). Connect the "
            "free flanges (a flange needs a mass, a support or a source to define its "
            "position), or give the missing element.")
