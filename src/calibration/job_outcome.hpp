#pragma once
// How one calibration job ended (a drop-weight replicate set or a rock test run), recorded the same way for
// both: a numerical failure, or a requested step above the stable one, makes the job's result `numerical`
// (the point gets the failure penalty); any other error makes it `fatal` (the calibration stops with it);
// an interruption propagates (the job is abandoned: not a result of the point). The job's wall time is
// recorded in every case.
#include "core/error.hpp"

#include <chrono>
#include <stdexcept>

namespace ob {

/// Runs `body` and records in `r` (a result with `status`, `message`, `wall_seconds` and the statuses
/// `numerical` and `fatal`) how it ended.
template <class Result, class Body>
void run_recorded(Result& r, Body&& body) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
        body();
    } catch (const Interrupted&) {
        throw;
    } catch (const NumericalError& e) {
        r.status = Result::numerical;
        r.message = e.what();
    } catch (const std::domain_error& e) {  // a requested step above the stable one
        r.status = Result::numerical;
        r.message = e.what();
    } catch (const std::exception& e) {
        r.status = Result::fatal;
        r.message = e.what();
    }
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace ob
