// wmm-convert: NOAA's WMM coefficient file (WMM.COF) -> the two files GeographicLib's
// MagneticModel reads: NAME.wmm (text metadata) and NAME.wmm.cof (binary coefficients:
// 8-byte ID, then per set int32 N, int32 M, the cosine terms C(n,m) for m = 0..M, n = m..N,
// and the sine terms S(n,m) from m = 1 on, little-endian doubles, in nT; set 0 is the
// field at the epoch, set 1 its rate of change in nT/yr).
#include <bit>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "lauv_version.h"

namespace {

constexpr int kDegree = 12;

struct Coefficients {
  std::vector<double> g, h, g_dot, h_dot;  // indexed by k(n, m)
  double epoch_year = 0.0;
  std::string model_name;  // "WMM-2025"
  std::string release_date;
};

int index_of(int n, int m) { return m * kDegree - m * (m - 1) / 2 + n; }
constexpr int kTerms = (kDegree + 1) * (kDegree + 2) / 2;

Coefficients read_cof(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", path));
  Coefficients c;
  c.g.assign(kTerms, 0.0);
  c.h.assign(kTerms, 0.0);
  c.g_dot.assign(kTerms, 0.0);
  c.h_dot.assign(kTerms, 0.0);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(fmt::format("{}:1: empty file", path));
  std::istringstream header(line);
  if (!(header >> c.epoch_year >> c.model_name >> c.release_date))
    throw std::runtime_error(fmt::format("{}:1: expected 'EPOCH NAME DATE', got '{}'", path, line));
  int line_number = 1, terms = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;             // blank line
    if (line.compare(first, 4, "9999") == 0) break;      // the file's end marker
    std::istringstream fields(line);
    int n = 0, m = 0;
    double g = 0, h = 0, gd = 0, hd = 0;
    if (!(fields >> n >> m >> g >> h >> gd >> hd))
      throw std::runtime_error(fmt::format("{}:{}: expected 'n m g h dg dh', got '{}'", path, line_number, line));
    if (n < 1 || n > kDegree || m < 0 || m > n)
      throw std::runtime_error(fmt::format("{}:{}: degree/order ({}, {}) outside 1..{}", path, line_number, n, m, kDegree));
    const int k = index_of(n, m);
    c.g[k] = g;
    c.h[k] = h;
    c.g_dot[k] = gd;
    c.h_dot[k] = hd;
    ++terms;
  }
  if (terms != kTerms - 1)
    throw std::runtime_error(fmt::format("{}: {} coefficient lines, expected {}", path, terms, kTerms - 1));
  return c;
}

void put_le(std::ofstream& out, const void* data, std::size_t n) {
  static_assert(std::endian::native == std::endian::little, "the .cof format is little-endian");
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
}

void write_set(std::ofstream& out, const std::vector<double>& cos_terms, const std::vector<double>& sin_terms) {
  const std::int32_t n = kDegree, m = kDegree;
  put_le(out, &n, sizeof n);
  put_le(out, &m, sizeof m);
  for (int order = 0; order <= kDegree; ++order)
    for (int degree = order; degree <= kDegree; ++degree) put_le(out, &cos_terms[index_of(degree, order)], sizeof(double));
  for (int order = 1; order <= kDegree; ++order)
    for (int degree = order; degree <= kDegree; ++degree) put_le(out, &sin_terms[index_of(degree, order)], sizeof(double));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string first = argc > 1 ? argv[1] : "";
  if (argc == 2 && first == "--version") {
    std::printf("%s\n", lauv::version_line("wmm-convert").c_str());
    return 0;
  }
  const bool help = argc == 2 && (first == "--help" || first == "-h");
  if (argc != 4 || help) {
    std::fprintf(help ? stdout : stderr,
                 "usage: wmm-convert WMM.COF OUT_DIR NAME\n"
                 "Writes OUT_DIR/NAME.wmm and OUT_DIR/NAME.wmm.cof for GeographicLib's MagneticModel.\n"
                 "  -h, --help  this text;  --version  the version\n");
    return help ? 0 : 2;
  }
  try {
    const Coefficients c = read_cof(argv[1]);
    const std::string base = fmt::format("{}/{}", argv[2], argv[3]);
    const int year = static_cast<int>(c.epoch_year);
    // The ID must be exactly 8 characters: "WMM2025A".
    std::string id = c.model_name;
    std::erase(id, '-');
    id = (id + "AAAAAAAA").substr(0, 7) + "A";
    std::ofstream meta(base + ".wmm");
    meta << "WMMF-2\n"
         << "# Written by lauv-hil's wmm-convert from NOAA's " << c.model_name << " coefficient file.\n"
         << "Name            " << argv[3] << "\n"
         << "Description     World Magnetic Model " << year << "\n"
         << "Publisher       National Oceanic and Atmospheric Administration\n"
         << "ReleaseDate     " << c.release_date << "\n"
         << "Radius          6371200\n"
         << "NumModels       1\n"
         << "Epoch           " << year << "\n"
         << "DeltaEpoch      5\n"
         << "MinTime         " << year << "\n"
         << "MaxTime         " << year + 5 << "\n"
         << "MinHeight       -1000\n"
         << "MaxHeight       850000\n"
         << "Normalization   schmidt\n"
         << "ID              " << id << "\n";
    std::ofstream cof(base + ".wmm.cof", std::ios::binary);
    cof.write(id.data(), 8);
    write_set(cof, c.g, c.h);
    write_set(cof, c.g_dot, c.h_dot);
    if (!meta || !cof) throw std::runtime_error(fmt::format("{}: cannot write", base));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wmm-convert: %s\n", e.what());
    return 1;
  }
  return 0;
}
