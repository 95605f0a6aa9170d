//! The predicate dependency graph and its strongly connected components, in the order
//! evaluation needs them (dependencies first).

/// Strongly connected components of the graph `edges[v]` (v depends on each listed vertex),
/// each component listed after every component it depends on. Iterative Tarjan, so deep
/// dependency chains cannot overflow the stack.
pub(crate) fn components(edges: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let n = edges.len();
    const UNSEEN: u32 = u32::MAX;
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut out = Vec::new();
    let mut next = 0u32;
    // Call stack of (vertex, next edge to look at).
    let mut calls: Vec<(u32, usize)> = Vec::new();
    for root in 0..n as u32 {
        if index[root as usize] != UNSEEN {
            continue;
        }
        calls.push((root, 0));
        index[root as usize] = next;
        low[root as usize] = next;
        next += 1;
        stack.push(root);
        on_stack[root as usize] = true;
        while let Some(&(v, e)) = calls.last() {
            let vu = v as usize;
            if let Some(&w) = edges[vu].get(e) {
                if let Some(top) = calls.last_mut() {
                    top.1 += 1;
                }
                let wu = w as usize;
                if index[wu] == UNSEEN {
                    index[wu] = next;
                    low[wu] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[wu] = true;
                    calls.push((w, 0));
                } else if on_stack[wu] {
                    low[vu] = low[vu].min(index[wu]);
                }
                continue;
            }
            calls.pop();
            if let Some(&(parent, _)) = calls.last() {
                low[parent as usize] = low[parent as usize].min(low[vu]);
            }
            if low[vu] == index[vu] {
                let mut comp = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w as usize] = false;
                    comp.push(w);
                    if w == v {
                        break;
                    }
                }
                comp.sort_unstable();
                out.push(comp);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::components;

    #[test]
    fn dependencies_come_first_and_cycles_are_grouped() {
        // 0 -> 1 -> 2 -> 1, 3 isolated.
        let comps = components(&[vec![1], vec![2], vec![1], vec![]]);
        let pos = |v: u32| comps.iter().position(|c| c.contains(&v)).unwrap();
        assert_eq!(comps[pos(1)], vec![1, 2]);
        assert!(pos(1) < pos(0));
        assert_eq!(comps.len(), 3);
    }
}
