// Time to write the `paper` preset's dataset with images (39 frames of 1920 x 1080 colour and
// depth, PNG-encoded) with all cores, against one thread measured in the same run.
//
//   build/release/bench/bench_render [repeats=3]
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "pantilt/render/dataset_writer.hpp"
#include "bench_support.hpp"

namespace {

double seconds_to_write(const pantilt::sim::Scenario& scenario, unsigned threads) {
  std::string pattern = (std::filesystem::temp_directory_path() / "pantilt-bench-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  const std::filesystem::path directory = std::filesystem::path(pattern) / "dataset";
  pantilt::render::DatasetWriteOptions options;
  options.threads = threads;
  const auto start = std::chrono::steady_clock::now();
  pantilt::render::write_dataset(scenario, directory, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove_all(pattern);
  return seconds;
}

using pantilt::bench::median;

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const pantilt::sim::Scenario scenario = pantilt::sim::paper_scenario(1);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<double> parallel;
  std::vector<double> serial;
  for (int i = 0; i < repeats; ++i) {
    parallel.push_back(seconds_to_write(scenario, cores));
    serial.push_back(seconds_to_write(scenario, 1));
  }
  std::printf("| preset | frames | threads | median s | min s | speed-up vs 1 thread |\n|---|---|---|---|---|---|\n");
  const std::size_t frames = pantilt::sim::sweep_pulses(scenario).size();
  std::printf("| paper | %zu | 1 | %.2f | %.2f | 1.0x |\n", frames, median(serial), *std::min_element(serial.begin(), serial.end()));
  std::printf("| paper | %zu | %u | %.2f | %.2f | %.2fx |\n", frames, cores, median(parallel),
              *std::min_element(parallel.begin(), parallel.end()), median(serial) / median(parallel));
  return 0;
}
