//! Strongly connected components of a dependency graph (iterative Tarjan), used
//! by the loop check and by the simulator's scheduler.
//!
//! Edges point from a node to the nodes it *depends on*. Components come out
//! in dependency order: every component is emitted after all the components it
//! reaches, so concatenating them gives an evaluation order whenever there is
//! no loop.

/// Marker for "not yet visited".
const UNVISITED: u32 = u32::MAX;

/// The strongly connected components of the graph `succ` (node `v` depends on
/// the nodes `succ[v]`), dependencies first.
pub(crate) fn sccs(succ: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let n = succ.len();
    let mut index = vec![UNVISITED; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut call: Vec<(u32, usize)> = Vec::new();
    let mut counter = 0u32;
    let mut out = Vec::new();

    for root in 0..n {
        if index[root] != UNVISITED {
            continue;
        }
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root as u32);
        on_stack[root] = true;
        call.push((root as u32, 0));
        while let Some(&mut (v, ref mut i)) = call.last_mut() {
            let vu = v as usize;
            if *i < succ[vu].len() {
                let w = succ[vu][*i] as usize;
                *i += 1;
                if index[w] == UNVISITED {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w as u32);
                    on_stack[w] = true;
                    call.push((w as u32, 0));
                } else if on_stack[w] {
                    low[vu] = low[vu].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(p, _)) = call.last() {
                    let p = p as usize;
                    low[p] = low[p].min(low[vu]);
                }
                if low[vu] == index[vu] {
                    let mut comp = Vec::new();
                    loop {
                        let w = stack.pop().expect("tarjan stack");
                        on_stack[w as usize] = false;
                        comp.push(w);
                        if w == v {
                            break;
                        }
                    }
                    out.push(comp);
                }
            }
        }
    }
    out
}

/// Whether a component is a loop: more than one node, or a node depending on
/// itself.
pub(crate) fn is_loop(comp: &[u32], succ: &[Vec<u32>]) -> bool {
    comp.len() > 1 || succ[comp[0] as usize].contains(&comp[0])
}

/// One simple cycle inside a loop component, as a node sequence `v0, v1, ...,
/// vk` where each node depends on the next and `vk` depends on `v0`. Starts at
/// `comp`'s smallest node so that reports are deterministic.
pub(crate) fn cycle_in(comp: &[u32], succ: &[Vec<u32>]) -> Vec<u32> {
    let inside: std::collections::HashSet<u32> = comp.iter().copied().collect();
    let start = *comp.iter().min().expect("non-empty component");
    let mut path = vec![start];
    let mut pos = std::collections::HashMap::new();
    pos.insert(start, 0usize);
    let mut cur = start;
    loop {
        let next = succ[cur as usize]
            .iter()
            .copied()
            .find(|w| inside.contains(w))
            .expect("a loop component node has a successor inside the component");
        if let Some(&p) = pos.get(&next) {
            return path[p..].to_vec();
        }
        pos.insert(next, path.len());
        path.push(next);
        cur = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_and_loops() {
        // 0 -> 1 -> 2, 3 <-> 4, 5 -> 5
        let g = vec![vec![1], vec![2], vec![], vec![4], vec![3], vec![5]];
        let c = sccs(&g);
        let pos = |v: u32| c.iter().position(|comp| comp.contains(&v)).unwrap();
        assert!(pos(2) < pos(1) && pos(1) < pos(0));
        let loops: Vec<_> = c.iter().filter(|comp| is_loop(comp, &g)).collect();
        assert_eq!(loops.len(), 2);
        let cyc = cycle_in(&c[pos(3)], &g);
        assert_eq!(cyc, vec![3, 4]);
    }
}
