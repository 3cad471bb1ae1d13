// latticeskin shader contract: Eq. 1 and its Jacobian from the 64 control points of a cell,
// read row by row through the storage piece's ls_control_row() (uniform block, buffer
// texture or packed instances). Separable: each x-row of four points is reduced first (value
// and, for the Jacobian, x-derivative), then the four rows of a z-layer, then the layers, so
// every point is read once. Written out without loops: a loop that indexes the weight vectors
// by its counter costs llvmpipe several times the arithmetic.

vec3 ls_x_row(int first, vec4 wx) {
    vec3 p0, p1, p2, p3;
    ls_control_row(first, p0, p1, p2, p3);
    return wx.x * p0 + wx.y * p1 + wx.z * p2 + wx.w * p3;
}

vec3 ls_layer(int first, int sx, vec4 wx, vec4 wy) {
    return wy.x * ls_x_row(first, wx) + wy.y * ls_x_row(first + sx, wx) +
           wy.z * ls_x_row(first + 2 * sx, wx) + wy.w * ls_x_row(first + 3 * sx, wx);
}

// Sum of the cell's control points weighted by Eq. 1 at stu.
vec3 ls_ffd_sum(ivec3 cell, vec3 stu) {
    vec4 wx = ls_bspline_weights(stu.x);
    vec4 wy = ls_bspline_weights(stu.y);
    vec4 wz = ls_bspline_weights(stu.z);
    int sx = LS_LATTICE_SIZE.x;
    int sxy = LS_LATTICE_SIZE.x * LS_LATTICE_SIZE.y;
    int first = cell.x + sx * cell.y + sxy * cell.z;
    return wz.x * ls_layer(first, sx, wx, wy) + wz.y * ls_layer(first + sxy, sx, wx, wy) +
           wz.z * ls_layer(first + 2 * sxy, sx, wx, wy) +
           wz.w * ls_layer(first + 3 * sxy, sx, wx, wy);
}

// One row: its value (returned) and x-derivative.
vec3 ls_x_row_jacobian(int first, vec4 wx, vec4 dx, out vec3 x_derivative) {
    vec3 p0, p1, p2, p3;
    ls_control_row(first, p0, p1, p2, p3);
    x_derivative = dx.x * p0 + dx.y * p1 + dx.z * p2 + dx.w * p3;
    return wx.x * p0 + wx.y * p1 + wx.z * p2 + wx.w * p3;
}

// One z-layer's value (returned) and its s- and t-derivatives, accumulated row by row.
vec3 ls_layer_jacobian(int first, int sx, vec4 wx, vec4 dx, vec4 wy, vec4 dy, out vec3 ds,
                       out vec3 dt) {
    vec3 x_derivative;
    vec3 x = ls_x_row_jacobian(first, wx, dx, x_derivative);
    vec3 value = wy.x * x;
    ds = wy.x * x_derivative;
    dt = dy.x * x;
    x = ls_x_row_jacobian(first + sx, wx, dx, x_derivative);
    value += wy.y * x;
    ds += wy.y * x_derivative;
    dt += dy.y * x;
    x = ls_x_row_jacobian(first + 2 * sx, wx, dx, x_derivative);
    value += wy.z * x;
    ds += wy.z * x_derivative;
    dt += dy.z * x;
    x = ls_x_row_jacobian(first + 3 * sx, wx, dx, x_derivative);
    value += wy.w * x;
    ds += wy.w * x_derivative;
    dt += dy.w * x;
    return value;
}

// The same sum and its partial derivatives along s, t and u.
vec3 ls_ffd_sum_jacobian(ivec3 cell, vec3 stu, out vec3 ds, out vec3 dt, out vec3 du) {
    vec4 wx = ls_bspline_weights(stu.x);
    vec4 wy = ls_bspline_weights(stu.y);
    vec4 wz = ls_bspline_weights(stu.z);
    vec4 dx = ls_bspline_derivatives(stu.x);
    vec4 dy = ls_bspline_derivatives(stu.y);
    vec4 dz = ls_bspline_derivatives(stu.z);
    int sx = LS_LATTICE_SIZE.x;
    int sxy = LS_LATTICE_SIZE.x * LS_LATTICE_SIZE.y;
    int first = cell.x + sx * cell.y + sxy * cell.z;
    vec3 layer_ds, layer_dt;
    vec3 layer = ls_layer_jacobian(first, sx, wx, dx, wy, dy, layer_ds, layer_dt);
    vec3 position = wz.x * layer;
    ds = wz.x * layer_ds;
    dt = wz.x * layer_dt;
    du = dz.x * layer;
    layer = ls_layer_jacobian(first + sxy, sx, wx, dx, wy, dy, layer_ds, layer_dt);
    position += wz.y * layer;
    ds += wz.y * layer_ds;
    dt += wz.y * layer_dt;
    du += dz.y * layer;
    layer = ls_layer_jacobian(first + 2 * sxy, sx, wx, dx, wy, dy, layer_ds, layer_dt);
    position += wz.z * layer;
    ds += wz.z * layer_ds;
    dt += wz.z * layer_dt;
    du += dz.z * layer;
    layer = ls_layer_jacobian(first + 3 * sxy, sx, wx, dx, wy, dy, layer_ds, layer_dt);
    position += wz.w * layer;
    ds += wz.w * layer_ds;
    dt += wz.w * layer_dt;
    du += dz.w * layer;
    return position;
}
