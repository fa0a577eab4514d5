/*
 * native_scan: one pass over an OBJ file's bytes that reads the numbers of its v / vt / vn / f lines
 * (the part of OBJ reading that numpy cannot do quickly) and hands everything else back to Python.
 *
 * scan(data) -> (v, vt, vn, corners, counts, face_rows, state) or None
 *
 *   v, vt, vn   bytearrays of float64: 3, 2 and 3 per line (the first numbers of the line; a vt
 *               with one number gets v = 0)
 *   corners     bytearray of int64, 3 per face corner: zero-based (v, vt, vn) indices, -1 absent
 *   counts      bytearray of int64: corners per face line
 *   face_rows   bytearray of int64: the line index of each face line
 *   state       list of (line index, bytes) for the usemtl / mtllib / o / g / s lines, as written
 *               (from the keyword to the end of the line)
 *
 * The pass runs without the GIL (texture threads decode meanwhile).
 *
 * None means "irregular": something this scanner does not read exactly as the careful Python
 * parser (mtlstudio/obj.py, _parse_careful) does, which then reads the file and reports any error
 * with its line and column.  So the rule here is: accept only what is certainly read the same,
 * decline everything else.  In particular:
 *
 *   - numbers: [+-]digits[.digits][(e|E)[+-]digits] (or .digits); what Python's float() reads too,
 *     converted exactly (correctly rounded): Clinger's fast path when the digits fit in 53 bits
 *     and the power of ten is exact, otherwise CPython's own PyOS_string_to_double;
 *   - non-finite results, face indices of 0, indices out of range (a face may only use vertices
 *     written above it, as the careful parser counts), faces of fewer than 3 corners, corners
 *     with more than two slashes or no vertex index: declined;
 *   - bytes whose meaning differs between a byte scanner and Python's str.splitlines / str.split
 *     (NUL, backslash continuations, \v \f \x1c-\x1f, U+0085 / U+2028 / U+2029 line breaks, a
 *     non-ASCII byte before or inside a keyword): declined;
 *   - separators are spaces and tabs; lines end at \n, \r\n or \r; '#' ends the numbers of a
 *     v / vt / vn / f line (a comment after them).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    char *p;
    size_t len, cap;  /* bytes */
} Buf;

static int buf_grow(Buf *b, size_t extra) {
    if (b->len + extra <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 1 << 14;
    while (cap < b->len + extra)
        cap *= 2;
    char *p = PyMem_RawRealloc(b->p, cap); /* no GIL needed */
    if (!p)
        return -1;
    b->p = p;
    b->cap = cap;
    return 0;
}

static int put(Buf *b, const void *x, size_t bytes) {
    if (buf_grow(b, bytes) < 0)
        return -1;
    memcpy(b->p + b->len, x, bytes);
    b->len += bytes;
    return 0;
}

static const double POW10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

#define IS_DIGIT(c) ((unsigned char)((c) - '0') < 10)
#define IS_SEP(c) ((c) == ' ' || (c) == '\t')

/* The number at *pp (a token that ends at a separator, '#' or the line's end `end`).
 * Returns 1 and advances *pp, 0 when the token is no number of the accepted form (or not
 * finite), -1 when out of memory.  Runs without the GIL; the rare slow path takes it back. */
static int read_double(const char **pp, const char *end, double *out, PyThreadState **ts) {
    const char *s = *pp, *p = s;
    int neg = 0, any = 0, sig = 0, dropped = 0;
    long exp10 = 0;
    uint64_t m = 0;
    if (p < end && (*p == '+' || *p == '-')) {
        neg = *p == '-';
        p++;
    }
    for (; p < end && IS_DIGIT(*p); p++) {
        any = 1;
        if (m == 0 && *p == '0')
            continue;
        if (sig < 19) {
            m = m * 10 + (uint64_t)(*p - '0');
            sig++;
        } else {
            exp10++;
            dropped |= *p != '0';
        }
    }
    if (p < end && *p == '.') {
        for (p++; p < end && IS_DIGIT(*p); p++) {
            any = 1;
            if (m == 0 && *p == '0') {
                exp10--;
                continue;
            }
            if (sig < 19) {
                m = m * 10 + (uint64_t)(*p - '0');
                sig++;
                exp10--;
            } else {
                dropped |= *p != '0';
            }
        }
    }
    if (!any)
        return 0;
    if (p < end && (*p == 'e' || *p == 'E')) {
        int eneg = 0;
        long e = 0;
        p++;
        if (p < end && (*p == '+' || *p == '-')) {
            eneg = *p == '-';
            p++;
        }
        if (!(p < end && IS_DIGIT(*p)))
            return 0;
        for (; p < end && IS_DIGIT(*p); p++)
            if (e < 100000)
                e = e * 10 + (*p - '0');
        exp10 += eneg ? -e : e;
    }
    if (p < end && !IS_SEP(*p) && *p != '#')
        return 0;
    *pp = p;
    if (m == 0) {
        *out = neg ? -0.0 : 0.0;
        return 1;
    }
    if (!dropped && m <= ((uint64_t)1 << 53) && exp10 >= -22 && exp10 <= 22) {
        double v = (double)m;
        v = exp10 < 0 ? v / POW10[-exp10] : v * POW10[exp10];
        *out = neg ? -v : v;
        return 1;
    }
    /* exact conversion of the whole token by CPython (the same code as float()), with the GIL */
    char small[64];
    size_t n = (size_t)(p - s);
    char *tmp = n < sizeof small ? small : PyMem_RawMalloc(n + 1);
    if (!tmp)
        return -1;
    memcpy(tmp, s, n);
    tmp[n] = 0;
    char *stop;
    PyEval_RestoreThread(*ts);
    double v = PyOS_string_to_double(tmp, &stop, NULL);
    int ok = !(v == -1.0 && PyErr_Occurred()) && stop == tmp + n;
    if (PyErr_Occurred())
        PyErr_Clear();
    *ts = PyEval_SaveThread();
    if (tmp != small)
        PyMem_RawFree(tmp);
    if (!ok || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

/* A face index at *pp: 1 and the value, 0 when the field is empty (a '/', a separator or the
 * end follows), -1 when it is no plain integer. */
static int read_index(const char **pp, const char *end, int64_t *out) {
    const char *p = *pp;
    int neg = 0, digits = 0;
    int64_t x = 0;
    if (p < end && (*p == '+' || *p == '-')) {
        neg = *p == '-';
        p++;
    } else if (p == end || *p == '/' || IS_SEP(*p) || *p == '#') {
        return 0;
    }
    for (; p < end && IS_DIGIT(*p); p++) {
        if (++digits > 18)
            return -1;
        x = x * 10 + (*p - '0');
    }
    if (!digits)
        return -1;
    *pp = p;
    *out = neg ? -x : x;
    return 1;
}

/* Resolve an OBJ index against the `n` elements read so far: zero-based, or -1 when invalid. */
static int64_t resolve(int64_t i, int64_t n) {
    int64_t r = i > 0 ? i - 1 : n + i;
    return (i != 0 && r >= 0 && r < n) ? r : -1;
}

/* Bytes that Python's splitlines / split treat as line breaks or blanks and this scanner does
 * not, or that the careful parser treats specially (NUL, backslash). */
static unsigned char UNSAFE[256]; /* 1: never read here; 2, 3: the lead byte of U+0085 / U+2028, U+2029 */

static void make_tables(void) {
    const unsigned char list[] = {0, '\\', 0x0b, 0x0c, 0x1c, 0x1d, 0x1e, 0x1f};
    for (size_t i = 0; i < sizeof list; i++)
        UNSAFE[list[i]] = 1;
    UNSAFE[0xc2] = 2; /* U+0085 is C2 85 */
    UNSAFE[0xe2] = 3; /* U+2028, U+2029 are E2 80 A8, E2 80 A9 */
}

static int unsafe_bytes(const char *s, Py_ssize_t n) {
    const unsigned char *u = (const unsigned char *)s;
    for (Py_ssize_t i = 0; i < n; i++) {
        unsigned char k = UNSAFE[u[i]];
        if (!k)
            continue;
        if (k == 1)
            return 1;
        if (k == 2 && i + 1 < n && u[i + 1] == 0x85)
            return 1;
        if (k == 3 && i + 2 < n && u[i + 1] == 0x80 && (u[i + 2] == 0xa8 || u[i + 2] == 0xa9))
            return 1;
    }
    return 0;
}

typedef struct {
    Buf v, vt, vn, corners, counts, rows;
    Buf state; /* int64 triples: line index, offset of the keyword, length to the line's end */
} Scan;

enum { SCAN_OK = 0, SCAN_IRREGULAR = 1, SCAN_NO_MEMORY = -1 };

/* The pass itself, without the GIL (a texture thread can run meanwhile). */
static int scan_lines(const char *data, Py_ssize_t len, Scan *s, PyThreadState **ts) {
    const char *stop = data + len;
    int64_t nv = 0, nt = 0, nn = 0, row = 0;
    if (unsafe_bytes(data, len))
        return SCAN_IRREGULAR;
    for (const char *line = data; line < stop; row++) {
        const char *end = line;
        while (end < stop && *end != '\n' && *end != '\r')
            end++;
        const char *next = end < stop ? end + 1 + (*end == '\r' && end + 1 < stop && end[1] == '\n') : stop;
        const char *p = line;
        while (p < end && IS_SEP(*p))
            p++;
        line = next;
        if (p == end || *p == '#')
            continue;
        const char *kw = p;
        while (p < end && !IS_SEP(*p)) {
            if ((unsigned char)*p >= 0x80) /* Unicode blanks would split the keyword in Python */
                return SCAN_IRREGULAR;
            p++;
        }
        size_t kwlen = (size_t)(p - kw);
        if (kw[0] == 'v' && (kwlen == 1 || (kwlen == 2 && (kw[1] == 't' || kw[1] == 'n')))) {
            int kind = kwlen == 1 ? 0 : kw[1] == 't' ? 1 : 2;
            int want = kind == 1 ? 2 : 3, need = kind == 1 ? 1 : 3, got = 0;
            double x[3] = {0.0, 0.0, 0.0};
            for (;;) {
                while (p < end && IS_SEP(*p))
                    p++;
                if (p == end || *p == '#' || got == want) /* later words are not read (as in Python) */
                    break;
                int r = read_double(&p, end, &x[got], ts);
                if (r < 0)
                    return SCAN_NO_MEMORY;
                if (r == 0)
                    return SCAN_IRREGULAR;
                got++;
            }
            if (got < need)
                return SCAN_IRREGULAR;
            if (put(kind == 0 ? &s->v : kind == 1 ? &s->vt : &s->vn, x, want * sizeof(double)) < 0)
                return SCAN_NO_MEMORY;
            if (kind == 0)
                nv++;
            else if (kind == 1)
                nt++;
            else
                nn++;
        } else if (kwlen == 1 && kw[0] == 'f') {
            int64_t n = 0;
            for (;;) {
                while (p < end && IS_SEP(*p))
                    p++;
                if (p == end || *p == '#')
                    break;
                int64_t c[3] = {-1, -1, -1}, sizes[3] = {nv, nt, nn};
                for (int k = 0; k < 3; k++) {
                    int64_t raw;
                    int r = read_index(&p, end, &raw);
                    if (r < 0 || (r == 0 && k == 0))
                        return SCAN_IRREGULAR;
                    if (r == 1 && (c[k] = resolve(raw, sizes[k])) < 0)
                        return SCAN_IRREGULAR;
                    if (p < end && *p == '/') {
                        p++;
                        if (k == 2) /* a third slash */
                            return SCAN_IRREGULAR;
                    } else {
                        break;
                    }
                }
                if (p < end && !IS_SEP(*p) && *p != '#')
                    return SCAN_IRREGULAR;
                if (put(&s->corners, c, sizeof c) < 0)
                    return SCAN_NO_MEMORY;
                n++;
            }
            if (n < 3)
                return SCAN_IRREGULAR;
            if (put(&s->counts, &n, sizeof n) < 0 || put(&s->rows, &row, sizeof row) < 0)
                return SCAN_NO_MEMORY;
        } else if ((kwlen == 6 && (!memcmp(kw, "usemtl", 6) || !memcmp(kw, "mtllib", 6))) ||
                   (kwlen == 1 && (kw[0] == 'o' || kw[0] == 'g' || kw[0] == 's'))) {
            int64_t at[3] = {row, kw - data, end - kw};
            if (put(&s->state, at, sizeof at) < 0)
                return SCAN_NO_MEMORY;
        }
    }
    return SCAN_OK;
}

static PyObject *as_bytearray(Buf *b) {
    return PyByteArray_FromStringAndSize(b->p ? b->p : "", (Py_ssize_t)b->len);
}

static PyObject *scan(PyObject *Py_UNUSED(self), PyObject *arg) {
    Py_buffer view;
    if (PyObject_GetBuffer(arg, &view, PyBUF_SIMPLE) < 0)
        return NULL;
    Scan s;
    memset(&s, 0, sizeof s);
    PyThreadState *ts = PyEval_SaveThread();
    int status = scan_lines(view.buf, view.len, &s, &ts);
    PyEval_RestoreThread(ts);
    PyObject *result = NULL;
    if (status == SCAN_NO_MEMORY) {
        PyErr_NoMemory();
    } else if (status == SCAN_IRREGULAR) {
        result = Py_NewRef(Py_None);
    } else {
        Py_ssize_t n = (Py_ssize_t)(s.state.len / (3 * sizeof(int64_t)));
        PyObject *state = PyList_New(n);
        const int64_t *at = (const int64_t *)s.state.p;
        for (Py_ssize_t i = 0; state && i < n; i++, at += 3) {
            PyObject *item = Py_BuildValue("(Ly#)", (long long)at[0], (const char *)view.buf + at[1],
                                           (Py_ssize_t)at[2]);
            if (!item) {
                Py_CLEAR(state);
                break;
            }
            PyList_SET_ITEM(state, i, item);
        }
        Buf *bufs[6] = {&s.v, &s.vt, &s.vn, &s.corners, &s.counts, &s.rows};
        PyObject *arrays[6] = {NULL};
        int i = 0;
        while (state && i < 6 && (arrays[i] = as_bytearray(bufs[i])) != NULL)
            i++;
        if (i == 6)
            result = PyTuple_Pack(7, arrays[0], arrays[1], arrays[2], arrays[3], arrays[4], arrays[5], state);
        for (i = 0; i < 6; i++)
            Py_XDECREF(arrays[i]);
        Py_XDECREF(state);
    }
    PyBuffer_Release(&view);
    Buf *all[7] = {&s.v, &s.vt, &s.vn, &s.corners, &s.counts, &s.rows, &s.state};
    for (int i = 0; i < 7; i++)
        PyMem_RawFree(all[i]->p);
    return result;
}

static PyMethodDef methods[] = {
    {"scan", scan, METH_O, "scan(data) -> (v, vt, vn, corners, counts, face_rows, state) or None (irregular)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "native_scan", "The OBJ number scanner (see obj.py).", -1,
                                    methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit_native_scan(void) {
    make_tables();
    return PyModule_Create(&module);
}
