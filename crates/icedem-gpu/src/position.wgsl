// Positions on the device: an integer cell and an f32 offset (position.rs explains why).

// Separation b − a [m] of two positions in cells of size `l` [m]: the exact integer
// difference of the cells, then the difference of the offsets.
fn relative(cell_a: vec3<i32>, offset_a: vec3<f32>, cell_b: vec3<i32>, offset_b: vec3<f32>, l: f32) -> vec3<f32> {
    return vec3<f32>(cell_b - cell_a) * l + (offset_b - offset_a);
}

// Moves whole cells from the offset into the cell index so that the offset is in [0, l)
// again (exact: l is a power of two).
fn carry(cell: ptr<function, vec3<i32>>, offset: ptr<function, vec3<f32>>, l: f32) {
    let k = floor(*offset / l);
    *offset = *offset - k * l;
    *cell = *cell + vec3<i32>(k);
}
