//! After a commit, the directories it created are outputs, not temporaries:
//! the SIGINT/SIGTERM cleanup (run here directly) leaves them, and removes
//! what is still staged or scratch. One test per process: the cleanup ends
//! all tracking.

use slamhdl_io::{scratch, Outputs, Scratch};

#[test]
fn cleanup_keeps_committed_outputs_and_removes_scratch() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("new/out");
    let mut plan = Outputs::new("t", false);
    let o = plan.dir("--out", &out, |rel: &str| rel == "sub/a.txt").unwrap();
    let mut s = plan.stage();
    s.dir(o, vec![("sub/a.txt".into(), b"a".to_vec())]);
    s.commit().unwrap();
    let work = Scratch::new().unwrap();
    let work_path = work.path().to_path_buf();
    std::mem::forget(work);
    scratch::cleanup_all();
    assert_eq!(std::fs::read_to_string(out.join("sub/a.txt")).unwrap(), "a");
    assert!(!work_path.exists(), "scratch removed");
    assert!(Scratch::new().is_err(), "nothing new is tracked after the cleanup");
}
