#include "server/planning/growth/climatology.h"

#include <cmath>

namespace hh::growth {
namespace {

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace

double ClimatologyNitrateMmolPm3(double lat) {
  return 0.2 + 1.0 * std::exp(-(lat / 8.0) * (lat / 8.0)) + 9.5 * Sigmoid((lat - 47.0) / 5.0) +
         23.0 * Sigmoid((-lat - 47.0) / 4.0);
}

double ClimatologyPhosphateMmolPm3(double lat) {
  return 0.1 + 0.15 * std::exp(-(lat / 8.0) * (lat / 8.0)) + 0.75 * Sigmoid((lat - 47.0) / 5.0) +
         1.6 * Sigmoid((-lat - 47.0) / 4.0);
}

}  // namespace hh::growth
