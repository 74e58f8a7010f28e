//! The order of the loop solve: `z = (I - D22 Delta)^-1 (C2 x + D21 u)` is
//! solved in the order of the strongly connected components of the
//! structure of `D22` (block lower triangular). An occurrence whose row of
//! `D22` reaches no unsolved occurrence is solved alone (a row update, or
//! a division for a self-loop); only a component of several occurrences,
//! which depend on one another, needs a linear solve of its own size.

/// Strongly connected components of the graph `i -> j` (`i` depends on
/// `j`) on `0..n`, each sorted, in an order where every component comes
/// after the components it depends on (Tarjan, iterative).
pub(crate) fn components(n: usize, edge: &dyn Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    let adj: Vec<Vec<usize>> = (0..n)
        .map(|i| (0..n).filter(|&j| j != i && edge(i, j)).collect())
        .collect();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut out = Vec::new();
    let mut next = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        // (node, position in its adjacency list)
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut pos)) = call.last_mut() {
            if *pos < adj[v].len() {
                let u = adj[v][*pos];
                *pos += 1;
                if index[u] == usize::MAX {
                    index[u] = next;
                    low[u] = next;
                    next += 1;
                    stack.push(u);
                    on_stack[u] = true;
                    call.push((u, 0));
                } else if on_stack[u] {
                    low[v] = low[v].min(index[u]);
                }
            } else {
                call.pop();
                if let Some(&(parent, _)) = call.last() {
                    low[parent] = low[parent].min(low[v]);
                }
                if low[v] == index[v] {
                    let mut comp = Vec::new();
                    while let Some(x) = stack.pop() {
                        on_stack[x] = false;
                        comp.push(x);
                        if x == v {
                            break;
                        }
                    }
                    comp.sort_unstable();
                    out.push(comp);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_are_in_dependency_order() {
        // 0 -> 1, 1 -> 2, 2 -> 1, 3 -> 0
        let edges = [(0, 1), (1, 2), (2, 1), (3, 0)];
        let comps = components(4, &|i, j| edges.contains(&(i, j)));
        assert_eq!(comps, vec![vec![1, 2], vec![0], vec![3]]);
    }
}
