#include "calibration/optimiser.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

namespace ob {

double from_unit(const CalibrationParameter& p, double u) {
    u = std::clamp(u, 0.0, 1.0);
    if (p.log) return std::exp(std::log(p.lo) + u * (std::log(p.hi) - std::log(p.lo)));
    return p.lo + u * (p.hi - p.lo);
}

double to_unit(const CalibrationParameter& p, double value) {
    if (p.hi == p.lo) return 0.0;
    if (p.log) return (std::log(value) - std::log(p.lo)) / (std::log(p.hi) - std::log(p.lo));
    return (value - p.lo) / (p.hi - p.lo);
}

std::string optimiser_name(Optimiser a) {
    switch (a) {
        case Optimiser::ln_bobyqa:
            return "LN_BOBYQA";
        case Optimiser::ln_neldermead:
            return "LN_NELDERMEAD";
        case Optimiser::ln_sbplx:
            return "LN_SBPLX";
        case Optimiser::ln_cobyla:
            return "LN_COBYLA";
        case Optimiser::gn_direct_l:
            return "GN_DIRECT_L";
        case Optimiser::gn_crs2_lm:
            return "GN_CRS2_LM";
        case Optimiser::gp_ei:
            return "GP_EI";
    }
    return "?";
}

namespace {

nlopt::algorithm nlopt_algorithm(Optimiser a) {
    switch (a) {
        case Optimiser::ln_bobyqa:
            return nlopt::LN_BOBYQA;
        case Optimiser::ln_neldermead:
            return nlopt::LN_NELDERMEAD;
        case Optimiser::ln_sbplx:
            return nlopt::LN_SBPLX;
        case Optimiser::ln_cobyla:
            return nlopt::LN_COBYLA;
        case Optimiser::gn_direct_l:
            return nlopt::GN_DIRECT_L;
        case Optimiser::gn_crs2_lm:
            return nlopt::GN_CRS2_LM;
        case Optimiser::gp_ei:  // not an NLopt algorithm: calibrate.cpp runs minimise_gp_ei instead
            break;
    }
    return nlopt::LN_BOBYQA;
}

std::string result_name(nlopt::result r) {
    switch (r) {
        case nlopt::SUCCESS:
            return "success";
        case nlopt::STOPVAL_REACHED:
            return "stopval reached";
        case nlopt::FTOL_REACHED:
            return "ftol reached";
        case nlopt::XTOL_REACHED:
            return "xtol reached";
        case nlopt::MAXEVAL_REACHED:
            return "evaluation budget reached";
        case nlopt::MAXTIME_REACHED:
            return "time budget reached";
        case nlopt::FORCED_STOP:
            return "wall-time budget reached";
        default:
            return "nlopt result " + std::to_string(static_cast<int>(r));
    }
}

struct Context {
    const std::function<std::optional<double>(const std::vector<double>&)>* f;
    std::vector<double> best_u;
    double best = std::numeric_limits<double>::infinity();
    int calls = 0;
    bool stopped = false;
    std::exception_ptr error;  ///< an exception of f, carried across NLopt (which would swallow it)
};

}  // namespace

OptimiserOutcome minimise(const OptimiseSpec& o, const std::vector<double>& u0,
                          const std::function<std::optional<double>(const std::vector<double>&)>& f) {
    const std::size_t n = u0.size();
    nlopt::srand(o.seed);
    nlopt::opt opt(nlopt_algorithm(o.algorithm), static_cast<unsigned>(n));
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_maxeval(o.max_evaluations);
    opt.set_xtol_rel(o.xtol_rel);
    opt.set_ftol_abs(o.ftol_abs);
    opt.set_initial_step(std::vector<double>(n, o.initial_step));
    Context ctx{&f, u0, std::numeric_limits<double>::infinity(), 0, false, nullptr};
    opt.set_min_objective(
        [](unsigned, const double* x, double*, void* data) -> double {
            auto* c = static_cast<Context*>(data);
            std::vector<double> u(x, x + c->best_u.size());
            std::optional<double> v;
            try {
                v = (*c->f)(u);
            } catch (...) {
                c->error = std::current_exception();
                throw nlopt::forced_stop();
            }
            if (!v) {
                c->stopped = true;
                throw nlopt::forced_stop();
            }
            ++c->calls;
            if (*v < c->best) {
                c->best = *v;
                c->best_u = u;
            }
            return *v;
        },
        &ctx);
    std::vector<double> x = u0;
    for (double& v : x) v = std::clamp(v, 0.0, 1.0);
    double fx = 0.0;
    OptimiserOutcome out;
    try {
        out.stop_reason = result_name(opt.optimize(x, fx));
    } catch (const nlopt::forced_stop&) {
        out.stop_reason = "wall-time budget reached";
    } catch (const nlopt::roundoff_limited&) {
        out.stop_reason = "roundoff limited";
    }
    if (ctx.error) std::rethrow_exception(ctx.error);
    out.u = ctx.best_u;
    out.value = ctx.best;
    out.calls = ctx.calls;
    return out;
}

}  // namespace ob
