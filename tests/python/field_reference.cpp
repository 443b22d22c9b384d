// C++ reference for tests/python/test_field.py: evaluates the seed field through the C ABI
// (include/molten/field.h) on arrays read from a binary file, so that the Python binding can be
// compared with an independent call path.
// Usage: field_reference IN OUT corrected|literal
//   IN:  int64 n, double dt, int64 frame, then x[3n], v[3n], m[n], age[n] (little-endian doubles)
//   OUT: forces[3n] doubles
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "molten/field.h"

namespace {

bool readAll(std::FILE* f, void* dst, std::size_t bytes) { return std::fread(dst, 1, bytes, f) == bytes; }

int fail(const char* what) {
  std::fprintf(stderr, "field_reference: %s\n", what);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) return fail("usage: field_reference IN OUT corrected|literal");
  std::FILE* in = std::fopen(argv[1], "rb");
  if (!in) return fail("cannot open input");
  std::int64_t n = 0, frame = 0;
  double dt = 0.0;
  bool ok = readAll(in, &n, 8) && readAll(in, &dt, 8) && readAll(in, &frame, 8) && n >= 0;
  std::vector<double> x(ok ? 3 * n : 0), v(x.size()), m(ok ? n : 0), a(m.size()), forces(x.size());
  ok = ok && readAll(in, x.data(), 8 * x.size()) && readAll(in, v.data(), 8 * v.size()) &&
       readAll(in, m.data(), 8 * m.size()) && readAll(in, a.data(), 8 * a.size());
  std::fclose(in);
  if (!ok) return fail("short input file");

  molten_field_params params;
  molten_field_default_params(&params);
  params.mode = std::strcmp(argv[3], "literal") == 0 ? MOLTEN_FIELD_MODE_LITERAL : MOLTEN_FIELD_MODE_CORRECTED;
  molten_field* field = nullptr;
  if (molten_field_create(&params, &field) != MOLTEN_FIELD_OK) return fail("molten_field_create failed");
  const molten_field_status s = molten_field_evaluate(field, n, x.data(), v.data(), m.data(), a.data(), dt,
                                                      int(frame), forces.data());
  molten_field_destroy(field);
  if (s != MOLTEN_FIELD_OK) return fail(molten_field_error_string(s));

  std::FILE* out = std::fopen(argv[2], "wb");
  if (!out || std::fwrite(forces.data(), 8, forces.size(), out) != forces.size()) return fail("cannot write output");
  std::fclose(out);
  return 0;
}
