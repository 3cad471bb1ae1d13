// The lattice cage: one vertex per control point, read from the path's storage by
// ls_control_point(gl_VertexID) (the index buffer lists the lattice edges), so the cage costs
// no CPU work.

uniform mat4 u_model_view_projection;

out vec3 v_position;

void main() {
    v_position = ls_control_point(gl_VertexID);
    gl_Position = u_model_view_projection * vec4(v_position, 1.0);
}
