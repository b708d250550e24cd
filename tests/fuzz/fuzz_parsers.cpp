// vbic_fuzz_parsers: mutation fuzzing of every input vbic reads, through the library's own entry
// points, and the replay of the cases that once crashed, hung or were taken silently.
//   vbic_fuzz_parsers fuzz   --source DIR [--family NAME]... [--cases N] [--seconds S] [--seed K]
//                            [--timeout S] [--save DIR]
//   vbic_fuzz_parsers replay --source DIR [--timeout S]
// Each case runs in a child process (case_runner.hpp); it must either parse or throw a
// std::exception. A crash, a hang past the timeout or std::bad_alloc is a failure: the case is
// saved for the corpus and the exit status is 1. DIR is the repository (seeds and corpus under
// tests/fuzz/, meshes under data/).
#include "case_runner.hpp"
#include "mutator.hpp"
#include "parser_families.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace vbic::fuzz;

namespace {

struct Options {
  std::string mode;
  fs::path source;
  std::vector<std::string> families;
  long long cases = 2000;
  double seconds = 60;
  unsigned long long seed = 1;
  int timeout_s = 10;
  fs::path save = "fuzz-failures";
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "vbic_fuzz_parsers: %s\nusage: vbic_fuzz_parsers fuzz --source DIR [--family NAME]... [--cases N] "
               "[--seconds S] [--seed K] [--timeout S] [--save DIR]\n       vbic_fuzz_parsers replay --source DIR "
               "[--timeout S]\n",
               why.c_str());
  std::exit(2);
}

Options parse_options(int argc, char** argv) {
  Options o;
  if (argc < 2) usage("no mode given");
  o.mode = argv[1];
  if (o.mode != "fuzz" && o.mode != "replay") usage("unknown mode '" + o.mode + "'; expected fuzz or replay");
  for (int i = 2; i < argc; ++i) {
    const std::string key = argv[i];
    if (i + 1 >= argc) usage("'" + key + "' needs a value");
    const std::string value = argv[++i];
    try {
      if (key == "--source") o.source = value;
      else if (key == "--family") o.families.push_back(value);
      else if (key == "--cases") o.cases = std::stoll(value);
      else if (key == "--seconds") o.seconds = std::stod(value);
      else if (key == "--seed") o.seed = std::stoull(value);
      else if (key == "--timeout") o.timeout_s = std::stoi(value);
      else if (key == "--save") o.save = value;
      else usage("unknown option '" + key + "'");
    } catch (const std::logic_error&) {
      usage("'" + key + "': expected a number, got '" + value + "'");
    }
  }
  if (o.source.empty()) usage("--source is required");
  o.source = fs::absolute(o.source);
  if (o.cases < 1 || o.seconds <= 0 || o.timeout_s < 1) usage("--cases, --seconds and --timeout must be positive");
  return o;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write '" + path.string() + "'");
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A fresh folder per family with the files around its case.
fs::path family_work(const fs::path& root, const ParserFamily& family) {
  const fs::path work = root / family.name;
  fs::create_directories((work / family.case_file).parent_path());
  family.prepare(work);
  return work;
}

struct Counts {
  long long cases = 0, parsed = 0, rejected = 0, crashed = 0, hung = 0, oom = 0;
  double seconds = 0;
  [[nodiscard]] long long failures() const { return crashed + hung + oom; }
};

Counts fuzz_family(const Options& o, const ParserFamily& family, std::size_t index, const fs::path& root) {
  const fs::path data = o.source / "data";
  std::vector<std::string> seeds;
  for (const fs::path& f : files_in(o.source / "tests" / "fuzz" / "seeds" / family.name)) seeds.push_back(read_case_file(f, data));
  if (seeds.empty()) throw std::runtime_error("fuzz: no seeds for '" + family.name + "' in tests/fuzz/seeds/");
  const fs::path work = family_work(root, family);
  const fs::path case_path = work / family.case_file;
  // The seeds themselves must parse, or the mutations explore only the first error.
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    write_bytes(case_path, seeds[s]);
    const CaseResult r = run_case([&] { family.parse(case_path); }, o.timeout_s, work / "stderr.txt");
    if (r.outcome != Outcome::parsed) {
      throw std::runtime_error("fuzz: seed " + std::to_string(s) + " of '" + family.name + "' does not parse (" +
                               to_string(r.outcome) + "): " + r.detail);
    }
  }
  Counts c;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  for (long long k = 0; k < o.cases && elapsed() < o.seconds; ++k) {
    Mutator mutator(o.seed, (index << 40) + static_cast<std::uint64_t>(k));
    std::string bytes = seeds[static_cast<std::size_t>(k) % seeds.size()];
    const std::string how = mutator.mutate(bytes);
    if (family.fixup) family.fixup(bytes);
    write_bytes(case_path, bytes);
    const CaseResult r = run_case([&] { family.parse(case_path); }, o.timeout_s, work / "stderr.txt");
    ++c.cases;
    switch (r.outcome) {
      case Outcome::parsed: ++c.parsed; break;
      case Outcome::rejected: ++c.rejected; break;
      case Outcome::crashed: ++c.crashed; break;
      case Outcome::hung: ++c.hung; break;
      case Outcome::out_of_memory: ++c.oom; break;
    }
    if (r.outcome == Outcome::crashed || r.outcome == Outcome::hung || r.outcome == Outcome::out_of_memory) {
      fs::create_directories(o.save);
      const fs::path saved = o.save / (family.name + "-seed" + std::to_string(o.seed) + "-case" + std::to_string(k) +
                                       fs::path(family.case_file).extension().string());
      write_bytes(saved, bytes);
      std::printf("FAIL %s case %lld (%s): %s: %s -> %s\n", family.name.c_str(), k, how.c_str(), to_string(r.outcome),
                  r.detail.substr(0, 300).c_str(), saved.string().c_str());
      std::fflush(stdout);
    }
  }
  c.seconds = elapsed();
  return c;
}

int fuzz(const Options& o, const fs::path& root) {
  std::vector<ParserFamily> families = parser_families();
  std::vector<Counts> counts;
  std::vector<std::string> names;
  Counts total;
  for (std::size_t i = 0; i < families.size(); ++i) {
    const ParserFamily& f = families[i];
    if (!o.families.empty() && std::find(o.families.begin(), o.families.end(), f.name) == o.families.end()) continue;
    const Counts c = fuzz_family(o, f, i, root);
    std::printf("%-12s %6lld cases: %6lld parsed, %6lld rejected, %lld crashed, %lld hung, %lld out of memory (%.1f s)\n",
                f.name.c_str(), c.cases, c.parsed, c.rejected, c.crashed, c.hung, c.oom, c.seconds);
    std::fflush(stdout);
    names.push_back(f.name);
    counts.push_back(c);
    total.cases += c.cases, total.parsed += c.parsed, total.rejected += c.rejected;
    total.crashed += c.crashed, total.hung += c.hung, total.oom += c.oom, total.seconds += c.seconds;
  }
  if (names.empty()) usage("no family matches --family; the families are ply pcd xyz polyline scenario scene "
                           "calibration tum euroc vbic-seq rgb-png depth-png mesh-ply");
  std::printf("\n| family | cases | parsed | rejected | crashes | hangs | out of memory | wall (s) |\n"
              "| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Counts& c = counts[i];
    std::printf("| %s | %lld | %lld | %lld | %lld | %lld | %lld | %.0f |\n", names[i].c_str(), c.cases, c.parsed, c.rejected,
                c.crashed, c.hung, c.oom, c.seconds);
  }
  std::printf("| all (seed %llu) | %lld | %lld | %lld | %lld | %lld | %lld | %.0f |\n", o.seed, total.cases, total.parsed,
              total.rejected, total.crashed, total.hung, total.oom, total.seconds);
  return total.failures() == 0 ? 0 : 1;
}

// tests/fuzz/corpus/expected.txt: "family/file: fragment" per case. Each case must be rejected
// with a message holding the fragment (what was wrong, where); every corpus file must be listed.
int replay(const Options& o, const fs::path& root) {
  const fs::path corpus = o.source / "tests" / "fuzz" / "corpus";
  std::ifstream manifest(corpus / "expected.txt");
  if (!manifest) throw std::runtime_error("fuzz: cannot read '" + (corpus / "expected.txt").string() + "'");
  std::map<std::string, ParserFamily> by_name;
  for (ParserFamily& f : parser_families()) by_name.emplace(f.name, std::move(f));
  std::map<std::string, fs::path> works;
  std::vector<std::string> listed;
  int failures = 0, cases = 0;
  std::string line;
  for (int number = 1; std::getline(manifest, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t colon = line.find(": ");
    const std::string rel = line.substr(0, colon);
    const std::string family = rel.substr(0, rel.find('/'));
    if (colon == std::string::npos || !by_name.count(family)) {
      throw std::runtime_error("fuzz: expected.txt line " + std::to_string(number) +
                               ": expected 'family/file: message fragment' with a known family, got '" + line + "'");
    }
    const std::string fragment = line.substr(colon + 2);
    const ParserFamily& f = by_name.at(family);
    if (!works.count(family)) works[family] = family_work(root, f);
    const fs::path case_path = works[family] / f.case_file;
    write_bytes(case_path, read_case_file(corpus / rel, o.source / "data"));
    const CaseResult r = run_case([&] { f.parse(case_path); }, o.timeout_s, works[family] / "stderr.txt");
    ++cases;
    listed.push_back(rel);
    const bool ok = r.outcome == Outcome::rejected && r.detail.find(fragment) != std::string::npos;
    std::printf("%s %s: %s: %s\n", ok ? "ok  " : "FAIL", rel.c_str(), to_string(r.outcome), r.detail.c_str());
    if (!ok) {
      ++failures;
      if (r.outcome == Outcome::rejected) std::printf("     expected the message to hold '%s'\n", fragment.c_str());
    }
  }
  for (const auto& dir : fs::directory_iterator(corpus)) {
    if (!dir.is_directory()) continue;
    for (const fs::path& file : files_in(dir.path())) {
      const std::string rel = dir.path().filename().string() + "/" + file.filename().string();
      if (std::find(listed.begin(), listed.end(), rel) == listed.end()) {
        std::printf("FAIL %s: not listed in expected.txt\n", rel.c_str());
        ++failures;
      }
    }
  }
  std::printf("%d corpus cases, %d failed\n", cases, failures);
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse_options(argc, argv);
  char pattern[] = "/tmp/vbic-fuzz-XXXXXX";
  if (!::mkdtemp(pattern)) usage("cannot create a work folder under /tmp");
  const fs::path root = pattern;
  int status = 2;
  try {
    status = o.mode == "fuzz" ? fuzz(o, root) : replay(o, root);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vbic_fuzz_parsers: %s\n", e.what());
  }
  std::error_code ec;
  fs::remove_all(root, ec);
  return status;
}
