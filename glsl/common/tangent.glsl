// An orthonormal frame around a unit normal (Duff et al. 2017, "Building an Orthonormal
// Basis, Revisited"): continuous except at n.z = -1 exactly, never NaN.
#ifndef TANGENT_GLSL
#define TANGENT_GLSL

mat3 tangent_frame(vec3 n) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 bt = vec3(b, s + n.y * n.y * a, -n.y);
    return mat3(t, bt, n);
}

#endif
