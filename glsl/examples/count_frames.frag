#version 450
// Example of read-modify-write (tests/graph.rs): adds one to a persistent image each
// frame through additive blending, so that its value is the number of frames it has
// lived through. History buffers for temporal accumulation are kept the same way.
layout(location = 0) out vec4 out_count;

void main() {
    out_count = vec4(1.0);
}
