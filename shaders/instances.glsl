// latticeskin shader contract: instanced draws of an InstanceBatch (first piece of every
// instanced variant, before lattice.glsl). Call ls_select_instance(instance) (e.g. with
// gl_InstanceID, or gl_InstanceIndex - gl_BaseInstance in Vulkan) once at the start of main(),
// before any ls_* deformation function.

int ls_instance = 0;

void ls_select_instance(int instance) { ls_instance = instance; }
