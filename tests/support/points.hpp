// Point streams in tests: everything a source delivers, everything the simulator produces.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/point.hpp"
#include "mavtrack/sim/simulator.hpp"

namespace mavtrack::test {

/// Every point of `source` until its end. With `error`, an InputError ends the stream and its
/// message lands there (the points before it are returned); without, it propagates. With
/// `chunks`, the number of chunks delivered.
inline std::vector<Point> read_all(PointSource& source, std::string* error = nullptr, std::size_t* chunks = nullptr) {
  std::vector<Point> out;
  PointChunk c;
  std::size_t n = 0;
  try {
    while (source.next(c)) {
      out.insert(out.end(), c.points.begin(), c.points.end());
      ++n;
    }
  } catch (const InputError& e) {
    if (!error) throw;
    *error = e.what();
  }
  if (chunks) *chunks = n;
  return out;
}

/// The simulated recording of `sc`, chunk by chunk (kept in memory, so that several tracker
/// configurations see the same points).
inline std::vector<PointChunk> record(const Scenario& sc) {
  Simulator sim(sc);
  std::vector<PointChunk> chunks;
  PointChunk chunk;
  while (sim.next(chunk)) chunks.push_back(chunk);
  return chunks;
}

/// Every point the simulator produces for `sc`.
inline std::vector<Point> simulate_all(const Scenario& sc) {
  Simulator sim(sc);
  std::vector<Point> all;
  PointChunk c;
  while (sim.next(c)) all.insert(all.end(), c.points.begin(), c.points.end());
  return all;
}

}  // namespace mavtrack::test
