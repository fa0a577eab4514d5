/*
 * native_mipmaps: the mipmap chain of an 8-bit RGBA texture, made on the CPU (with the GIL released).
 *
 * chain(pixels, width, height, srgb) -> [level 1 bytes, level 2 bytes, ..., the 1 x 1 level]
 *
 * Each level is a 2 x 2 box reduction of the one above (GL's sizes: max(1, n / 2) each way; an odd
 * last row or column is left out, a side of 1 is used twice).  Colour of an sRGB texture is
 * averaged in linear light (decoded, averaged, encoded again, as the GL spec recommends for
 * glGenerateMipmap), raw data and alpha as stored.
 *
 * Why: Mesa's llvmpipe makes the chain by rendering every level with a blit shader, 1.5 ms for a
 * 384 x 384 texture on the two-core CI machine; this is 0.2 ms and runs beside other work.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>

static uint16_t DECODE[256];   /* sRGB code -> linear x 65535 */
static uint8_t ENCODE[65536];  /* linear x 65535 -> nearest sRGB code */

static double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4); }
static double linear_to_srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }

static void make_tables(void) {
    for (int i = 0; i < 256; i++)
        DECODE[i] = (uint16_t)lround(srgb_to_linear(i / 255.0) * 65535.0);
    for (int i = 0; i < 65536; i++) {
        long code = lround(linear_to_srgb(i / 65535.0) * 255.0);
        ENCODE[i] = (uint8_t)(code < 0 ? 0 : code > 255 ? 255 : code);
    }
}

/* One level down: src is w x h, dst max(1, w / 2) x max(1, h / 2). */
static void halve(const uint8_t *src, int w, int h, uint8_t *dst, int srgb) {
    int dw = w > 1 ? w / 2 : 1, dh = h > 1 ? h / 2 : 1;
    size_t row = (size_t)w * 4;
    size_t dx = w > 1 ? 4 : 0, dy = h > 1 ? row : 0; /* a side of 1 is used twice */
    for (int y = 0; y < dh; y++) {
        const uint8_t *a = src + (size_t)(h > 1 ? 2 * y : 0) * row;
        uint8_t *out = dst + (size_t)y * dw * 4;
        for (int x = 0; x < dw; x++, a += 2 * dx, out += 4) {
            const uint8_t *b = a + dx, *c = a + dy, *d = a + dy + dx;
            if (srgb) {
                out[0] = ENCODE[(DECODE[a[0]] + DECODE[b[0]] + DECODE[c[0]] + DECODE[d[0]] + 2) >> 2];
                out[1] = ENCODE[(DECODE[a[1]] + DECODE[b[1]] + DECODE[c[1]] + DECODE[d[1]] + 2) >> 2];
                out[2] = ENCODE[(DECODE[a[2]] + DECODE[b[2]] + DECODE[c[2]] + DECODE[d[2]] + 2) >> 2];
            } else {
                out[0] = (uint8_t)((a[0] + b[0] + c[0] + d[0] + 2) >> 2);
                out[1] = (uint8_t)((a[1] + b[1] + c[1] + d[1] + 2) >> 2);
                out[2] = (uint8_t)((a[2] + b[2] + c[2] + d[2] + 2) >> 2);
            }
            out[3] = (uint8_t)((a[3] + b[3] + c[3] + d[3] + 2) >> 2);
        }
    }
}

static PyObject *chain(PyObject *Py_UNUSED(self), PyObject *args) {
    Py_buffer view;
    int w, h, srgb;
    if (!PyArg_ParseTuple(args, "y*iip", &view, &w, &h, &srgb))
        return NULL;
    if (w < 1 || h < 1 || view.len != (Py_ssize_t)w * h * 4) {
        PyBuffer_Release(&view);
        return PyErr_Format(PyExc_ValueError, "chain: %zd bytes for a %d x %d RGBA image", view.len, w, h);
    }
    int n = 0;
    for (int a = w, b = h; a > 1 || b > 1; n++) {
        a = a > 1 ? a / 2 : 1;
        b = b > 1 ? b / 2 : 1;
    }
    PyObject *levels = PyList_New(n);
    if (!levels) {
        PyBuffer_Release(&view);
        return NULL;
    }
    uint8_t **dst = PyMem_Malloc(sizeof(uint8_t *) * (n ? n : 1));
    if (!dst) {
        Py_DECREF(levels);
        PyBuffer_Release(&view);
        return PyErr_NoMemory();
    }
    for (int i = 0, a = w, b = h; i < n; i++) {
        a = a > 1 ? a / 2 : 1;
        b = b > 1 ? b / 2 : 1;
        PyObject *level = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)a * b * 4);
        if (!level) {
            PyMem_Free(dst);
            Py_DECREF(levels);
            PyBuffer_Release(&view);
            return NULL;
        }
        PyList_SET_ITEM(levels, i, level);
        dst[i] = (uint8_t *)PyBytes_AS_STRING(level);
    }
    Py_BEGIN_ALLOW_THREADS
    const uint8_t *src = view.buf;
    for (int i = 0, a = w, b = h; i < n; i++) {
        halve(src, a, b, dst[i], srgb);
        src = dst[i];
        a = a > 1 ? a / 2 : 1;
        b = b > 1 ? b / 2 : 1;
    }
    Py_END_ALLOW_THREADS
    PyMem_Free(dst);
    PyBuffer_Release(&view);
    return levels;
}

static PyMethodDef methods[] = {
    {"chain", chain, METH_VARARGS, "chain(pixels, width, height, srgb) -> [bytes of level 1, 2, ..., 1 x 1]"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "native_mipmaps", "Mipmap chains made on the CPU.", -1,
                                    methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit_native_mipmaps(void) {
    make_tables();
    return PyModule_Create(&module);
}
