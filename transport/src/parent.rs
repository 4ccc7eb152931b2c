//! A child of the group leaves when its coordinator does, and the last to leave takes the
//! group's files with it.

/// Asks the kernel for SIGTERM when the parent dies (with iceoryx2's handler installed, that
/// is a termination request), then checks that the parent is still `parent`: it may have died
/// before the request. False when it has.
pub fn die_with_parent(parent: u32) -> bool {
    // SAFETY: prctl with PR_SET_PDEATHSIG takes a signal number and no pointers.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
    }
    parent_alive(parent)
}

/// Whether this process's parent is still `parent`.
pub fn parent_alive(parent: u32) -> bool {
    // SAFETY: getppid has no preconditions.
    let ppid = unsafe { libc::getppid() };
    ppid as u32 == parent
}
