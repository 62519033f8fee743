#pragma once
// Quaternion and continuous-6D helpers with HumanML3D's conventions (common/quaternion.py), on
// GLM types. glm::qua is stored x,y,z,w (GLM_FORCE_XYZW_ONLY) but constructed as (w, x, y, z).
// The arithmetic follows the reference's operation order (it runs in float32), so that the
// float instantiations reproduce HumanML3D's numbers to the last bits where possible.
// HumanML3D's 6D representation of a rotation matrix R is its first column then its second:
// [R00, R10, R20, R01, R11, R21].
#include <array>
#include <cmath>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace come {

template <typename T>
using Quat = glm::qua<T, glm::defaultp>;
template <typename T>
using Vec3 = glm::vec<3, T, glm::defaultp>;
template <typename T>
using Mat3 = glm::mat<3, 3, T, glm::defaultp>;

template <typename T = float>
inline Quat<T> qIdentity() {
    return Quat<T>(T(1), T(0), T(0), T(0));
}

template <typename T>
inline Vec3<T> cross3(const Vec3<T>& a, const Vec3<T>& b) {
    return Vec3<T>(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

// Hamilton product a*b (apply b, then a).
template <typename T>
inline Quat<T> qmul(const Quat<T>& a, const Quat<T>& b) {
    const T w = a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z;
    const T x = a.x * b.w + a.w * b.x - a.z * b.y + a.y * b.z;
    const T y = a.y * b.w + a.z * b.x + a.w * b.y - a.x * b.z;
    const T z = a.z * b.w - a.y * b.x + a.x * b.y + a.w * b.z;
    return Quat<T>(w, x, y, z);
}

// Inverse of a unit quaternion (the conjugate), as HumanML3D's qinv.
template <typename T>
inline Quat<T> qinv(const Quat<T>& q) {
    return Quat<T>(q.w, -q.x, -q.y, -q.z);
}

// Rotates v by the unit quaternion q: v + 2 (w (u x v) + u x (u x v)).
template <typename T>
inline Vec3<T> qrot(const Quat<T>& q, const Vec3<T>& v) {
    const Vec3<T> u(q.x, q.y, q.z);
    const Vec3<T> uv = cross3(u, v);
    const Vec3<T> uuv = cross3(u, uv);
    return v + T(2) * (q.w * uv + uuv);
}

template <typename T>
inline Quat<T> qnormalize(const Quat<T>& q) {
    const T n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    return Quat<T>(q.w / n, q.x / n, q.y / n, q.z / n);
}

// The shortest-arc rotation taking direction a to direction b (HumanML3D's qbetween: w from
// |a||b| + a.b, xyz from a x b, then normalized; a and b need not be unit length). Undefined
// (NaN) for opposite directions, as in the reference.
template <typename T>
inline Quat<T> qbetween(const Vec3<T>& a, const Vec3<T>& b) {
    const Vec3<T> v = cross3(a, b);
    const T aa = a.x * a.x + a.y * a.y + a.z * a.z;
    const T bb = b.x * b.x + b.y * b.y + b.z * b.z;
    const T w = std::sqrt(aa * bb) + (a.x * b.x + a.y * b.y + a.z * b.z);
    return qnormalize(Quat<T>(w, v.x, v.y, v.z));
}

// HumanML3D's yaw quaternion (cos a, 0, sin a, 0): a rotation by 2a about +Y.
template <typename T>
inline Quat<T> qYawHalfAngle(T a) {
    return Quat<T>(std::cos(a), T(0), std::sin(a), T(0));
}

// quaternion_to_matrix (scaled by 2 / |q|^2, so q need not be unit). m[c][r] is column c.
template <typename T>
inline Mat3<T> quatToMatrix(const Quat<T>& q) {
    const T r = q.w, i = q.x, j = q.y, k = q.z;
    const T s = T(2) / (r * r + i * i + j * j + k * k);
    Mat3<T> m;
    m[0][0] = 1 - s * (j * j + k * k);
    m[1][0] = s * (i * j - k * r);
    m[2][0] = s * (i * k + j * r);
    m[0][1] = s * (i * j + k * r);
    m[1][1] = 1 - s * (i * i + k * k);
    m[2][1] = s * (j * k - i * r);
    m[0][2] = s * (i * k - j * r);
    m[1][2] = s * (j * k + i * r);
    m[2][2] = 1 - s * (i * i + j * j);
    return m;
}

// Rotation matrix -> unit quaternion with w >= 0 (Shepperd's method, robust near 180 degrees).
template <typename T>
inline Quat<T> matrixToQuat(const Mat3<T>& m) {
    const T m00 = m[0][0], m11 = m[1][1], m22 = m[2][2];
    const T trace = m00 + m11 + m22;
    Quat<T> q;
    if (trace > 0) {
        const T s = std::sqrt(trace + 1) * 2;
        q = Quat<T>(s / 4, (m[1][2] - m[2][1]) / s, (m[2][0] - m[0][2]) / s,
                    (m[0][1] - m[1][0]) / s);
    } else if (m00 > m11 && m00 > m22) {
        const T s = std::sqrt(1 + m00 - m11 - m22) * 2;
        q = Quat<T>((m[1][2] - m[2][1]) / s, s / 4, (m[1][0] + m[0][1]) / s,
                    (m[2][0] + m[0][2]) / s);
    } else if (m11 > m22) {
        const T s = std::sqrt(1 + m11 - m00 - m22) * 2;
        q = Quat<T>((m[2][0] - m[0][2]) / s, (m[1][0] + m[0][1]) / s, s / 4,
                    (m[2][1] + m[1][2]) / s);
    } else {
        const T s = std::sqrt(1 + m22 - m00 - m11) * 2;
        q = Quat<T>((m[0][1] - m[1][0]) / s, (m[2][0] + m[0][2]) / s, (m[2][1] + m[1][2]) / s,
                    s / 4);
    }
    if (q.w < 0) q = Quat<T>(-q.w, -q.x, -q.y, -q.z);
    return qnormalize(q);
}

// quaternion_to_cont6d: the matrix's first two columns, out[0..2] = column 0.
template <typename T>
inline void quatToCont6d(const Quat<T>& q, T* out) {
    const Mat3<T> m = quatToMatrix(q);
    for (int r = 0; r < 3; ++r) {
        out[r] = m[0][r];
        out[3 + r] = m[1][r];
    }
}

// cont6d_to_matrix: x = normalize(c0), z = normalize(x cross c1), y = z cross x; columns x, y, z.
template <typename T>
inline Mat3<T> cont6dToMatrix(const T* c6) {
    const Vec3<T> xr(c6[0], c6[1], c6[2]), yr(c6[3], c6[4], c6[5]);
    const Vec3<T> x = xr / std::sqrt(xr.x * xr.x + xr.y * xr.y + xr.z * xr.z);
    Vec3<T> z = cross3(x, yr);
    z = z / std::sqrt(z.x * z.x + z.y * z.y + z.z * z.z);
    const Vec3<T> y = cross3(z, x);
    return Mat3<T>(x, y, z);
}

template <typename T>
inline Quat<T> cont6dToQuat(const T* c6) {
    return matrixToQuat(cont6dToMatrix(c6));
}

// Matrix-vector product with the same summation order as numpy/torch matmul.
template <typename T>
inline Vec3<T> matVec(const Mat3<T>& m, const Vec3<T>& v) {
    return Vec3<T>(m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z,
                   m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
                   m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z);
}

// Makes a sequence continuous (HumanML3D's qfix): q[i] takes the sign that has a non-negative
// dot product with q[i-1]. `stride` is the distance between consecutive frames of one joint.
template <typename T>
inline void qfix(Quat<T>* q, int count, int stride = 1) {
    // The reference compares the original neighbours and flips by the accumulated parity.
    bool flip = false;
    Quat<T> previous = count > 0 ? q[0] : Quat<T>();
    for (int i = 1; i < count; ++i) {
        Quat<T>& a = q[static_cast<size_t>(i) * stride];
        const Quat<T> original = a;
        const T dot = a.w * previous.w + a.x * previous.x + a.y * previous.y + a.z * previous.z;
        if (dot < 0) flip = !flip;
        if (flip) a = Quat<T>(-a.w, -a.x, -a.y, -a.z);
        previous = original;
    }
}

}  // namespace come
