// The prelude of every IceDEM kernel (kernel.rs prepends it): the workgroup size and the
// item number of a 2D dispatch grid (at most 65,535 workgroups per dimension).

const WORKGROUP: u32 = 64u;

// Item number of the invocation at `gid` in a grid of `groups` workgroups.
fn item(gid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return gid.x + gid.y * groups.x * WORKGROUP;
}
