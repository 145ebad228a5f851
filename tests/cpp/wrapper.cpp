// Tests of the C++17 wrapper (include/nartplan.hpp), built twice: with
// exceptions (errors are nart::error) and with -fno-exceptions (errors are
// nart::result<T>). Every result of the wrapper is compared with the C API's
// for the same inputs, bit for bit (the two run side by side on two planners).
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <type_traits>
#include <utility>

#include "nartplan.hpp"

#if NART_HPP_HAS_EXCEPTIONS
#include <stdexcept>
#include <string>
#endif

namespace {

int failures = 0;
int checks = 0;

void check(bool ok, const char *what, int line) {
    checks++;
    if (!ok) {
        failures++;
        std::printf("FAIL line %d: %s\n", line, what);
    }
}
#define CHECK(c) check((c), #c, __LINE__)

#if defined(NART_HPP_NO_EXCEPTIONS)
const char *const mode = "result<T> (NART_HPP_NO_EXCEPTIONS)";
[[noreturn]] void die(const nart::error_info &e, const char *expr, int line) {
    std::printf("FAIL line %d: %s: %s: %s: %s\n", line, expr, e.function(),
                nart_status_str(e.status()), e.message());
    std::exit(1);
}
template <class T>
T unwrap(nart::result<T> r, const char *expr, int line) {
    if (!r) die(r.error(), expr, line);
    return std::move(r).value();
}
inline void unwrap(nart::result<void> r, const char *expr, int line) {
    if (!r) die(r.error(), expr, line);
}
#define U(x) unwrap((x), #x, __LINE__)
// Runs `expr`, expects it to fail with `st` and a message containing `sub`.
#define EXPECT_ERR(expr, st, sub)                                                        \
    do {                                                                                 \
        auto r_ = (expr);                                                                \
        expect_error(!r_.ok(), r_.error().status(), r_.error().message(), (st), (sub),  \
                     #expr, __LINE__);                                                   \
    } while (0)
#else
const char *const mode = "exceptions (nart::error)";
#define U(x) (x)
#define EXPECT_ERR(expr, st, sub)                                                     \
    do {                                                                              \
        bool thrown_ = false;                                                         \
        nart_status got_ = NART_OK;                                                   \
        std::string msg_;                                                             \
        try {                                                                         \
            (void)(expr);                                                             \
        } catch (const nart::error &e_) {                                             \
            thrown_ = true;                                                           \
            got_ = e_.status();                                                       \
            msg_ = e_.message();                                                      \
        }                                                                             \
        expect_error(thrown_, got_, msg_.c_str(), (st), (sub), #expr, __LINE__);       \
    } while (0)
#endif

void expect_error(bool failed, nart_status got, const char *msg, nart_status want,
                  const char *sub, const char *expr, int line) {
    checks++;
    if (!failed || got != want || std::strstr(msg, sub) == nullptr) {
        failures++;
        std::printf("FAIL line %d: %s: failed=%d status %d (want %d) message '%s' (want '%s')\n",
                    line, expr, failed ? 1 : 0, static_cast<int>(got), static_cast<int>(want), msg,
                    sub);
    }
}

std::uint32_t bits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

alignas(NART_PLANNER_ALIGN_MAX) unsigned char c_memory[NART_PLANNER_SIZE_MAX];
alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) unsigned char c_scratch_memory[NART_REPLAN_SCRATCH_SIZE_MAX];
nart::planner_storage storage_a, storage_b, storage_c;
nart::replan_scratch_storage scratch_storage;

// Environment A as tests/c/example.c sets it up: MUG, three free UAVs.
nart_mission_config env_a() {
    nart_mission_config m = nart::mission_config_default();
    m.cooperation.use_case = NART_USE_CASE_MUG;
    return m;
}

nart_plan_config run_config(std::uint64_t seed, std::uint64_t budget, std::uint32_t chains) {
    nart_plan_config r = nart::plan_config_default();
    r.seed = seed;
    r.budget = budget;
    r.chains = chains;
    return r;
}

// The same mission through the C API (the reference), built.
nart_planner *c_planner(const nart_mission_config &m) {
    nart_planner *p = nullptr;
    if (nart_planner_init(c_memory, sizeof c_memory, &m, &p) != NART_OK) std::exit(1);
    for (int i = 0; i < 3; i++) nart_planner_add_uav(p);
    if (nart_planner_build(p) != NART_OK) std::exit(1);
    return p;
}

nart::planner cxx_planner(nart::planner_storage &st, const nart_mission_config &m) {
    nart::planner p = U(nart::planner::init(st.bytes(), m));
    for (int i = 0; i < 3; i++) U(p.add_uav());
    U(p.build());
    return p;
}

// The plan, objective, paths (both readers) and metrics of `p` equal the C planner's `c`.
void same_as_c(nart::planner &p, nart_planner *c, const char *what) {
    std::printf("     comparing with the C API: %s\n", what);
    nart_objective co;
    CHECK(nart_planner_objective(c, &co) == NART_OK);
    nart_objective o = U(p.objective());
    CHECK(bits(o.j) == bits(co.j) && bits(o.e) == bits(co.e) &&
          bits(o.penalty) == bits(co.penalty) && o.missed_rendezvous == co.missed_rendezvous);
    std::size_t cn = 0;
    CHECK(nart_planner_uav_count(c, &cn) == NART_OK);
    std::size_t n = U(p.uav_count());
    CHECK(n == cn && n == 3);
    for (std::size_t u = 0; u < n; u++) {
        std::uint16_t ccells[NART_MAX_STEPS];
        std::size_t clen = 0;
        CHECK(nart_path_cells(c, u, ccells, NART_MAX_STEPS, &clen) == NART_OK);
        nart::cell_path cells = U(p.path_cells(u));
        CHECK(U(p.path_length(u)) == clen);
        CHECK(cells.size() == clen && std::memcmp(cells.data(), ccells, clen * sizeof ccells[0]) == 0);
        std::uint16_t buf[NART_MAX_STEPS];
        nart::span<std::uint16_t> got = U(p.path_cells(u, buf));
        CHECK(got.data() == buf && got.size() == clen && std::memcmp(buf, ccells, clen * 2) == 0);

        nart_waypoint cw[NART_MAX_STEPS];
        std::size_t wlen = 0;
        CHECK(nart_path_waypoints(c, u, cw, NART_MAX_STEPS, &wlen) == NART_OK);
        nart::waypoint_path w = U(p.path_waypoints(u));
        CHECK(w.size() == wlen && wlen == clen);
        for (std::size_t i = 0; i < wlen && i < w.size(); i++) {
            CHECK(bits(w[i].x_m) == bits(cw[i].x_m) && bits(w[i].y_m) == bits(cw[i].y_m) &&
                  bits(w[i].z_m) == bits(cw[i].z_m));
        }
    }
    nart_metrics cm;
    CHECK(nart_evaluate(c, &cm) == NART_OK);
    nart_metrics m = U(p.evaluate());
    CHECK(bits(m.j) == bits(cm.j) && bits(m.e) == bits(cm.e) && bits(m.tpoc) == bits(cm.tpoc) &&
          bits(m.ep) == bits(cm.ep) && m.etr == cm.etr && bits(m.eart) == bits(cm.eart) &&
          bits(m.etak) == bits(cm.etak) && bits(m.eik) == bits(cm.eik) &&
          m.n_uavs == cm.n_uavs && m.n_agents == cm.n_agents);
    for (std::size_t u = 0; u < m.n_uavs && u < NART_MAX_AGENTS; u++) {
        CHECK(m.lifetimes[u] == cm.lifetimes[u] && bits(m.energy_used[u]) == bits(cm.energy_used[u]));
    }
}

void test_types() {
    std::printf("ok   planner and replan_scratch: movable, not copyable (static_asserts)\n");
    static_assert(!std::is_copy_constructible<nart::planner>::value, "planner copyable");
    static_assert(!std::is_copy_assignable<nart::planner>::value, "planner copy-assignable");
    static_assert(std::is_nothrow_move_constructible<nart::planner>::value, "planner move");
    static_assert(std::is_nothrow_move_assignable<nart::planner>::value, "planner move=");
    static_assert(!std::is_copy_constructible<nart::replan_scratch>::value, "scratch copyable");
    static_assert(std::is_nothrow_move_constructible<nart::replan_scratch>::value, "scratch move");
#if defined(NART_HPP_NO_EXCEPTIONS)
    static_assert(std::is_same<nart::ret<int>, nart::result<int>>::value, "ret is result");
#else
    static_assert(std::is_same<nart::ret<int>, int>::value, "ret is T");
    static_assert(std::is_base_of<std::runtime_error, nart::error>::value, "error base");
#endif
    CHECK(std::strcmp(nart::version(), NART_VERSION) == 0);
    // clamp(budget / 500,000, 1, 15) chains (15 without a budget, 0).
    CHECK(nart::plan_config_for_budget(20000).chains == 1);
    CHECK(nart::plan_config_for_budget(20000).budget == 20000);
    CHECK(nart::plan_config_for_budget(3000000).chains == 6);
    CHECK(nart::plan_config_for_budget(0).chains == 15);
}

// Environment A: the wrapper's plan is the C API's, bit for bit.
void test_plan_equals_c() {
    nart_mission_config m = env_a();
    nart_plan_config run = run_config(7, 20000, 15);
    nart_planner *c = c_planner(m);
    nart_status cs = nart_plan(c, &run, nullptr, nullptr);
    nart::planner p = cxx_planner(storage_a, m);
    nart_status s = U(p.plan(run));
    // 20000 candidates is less than one chain's schedule: the budget stops it.
    CHECK(s == NART_BUDGET_REACHED && cs == NART_BUDGET_REACHED);
    same_as_c(p, c, "environment A, seed 7, budget 20000, 15 chains");
    // With a callback that never cancels, the same plan.
    std::uint64_t calls = 0, last_done = 0;
    nart::planner q = cxx_planner(storage_b, m);
    s = U(q.plan(run, [&](std::uint64_t done, std::uint64_t total) {
        calls++;
        last_done = done;
        return done <= total;
    }));
    CHECK(s == NART_BUDGET_REACHED && calls > 0 && last_done <= run.budget);
    same_as_c(q, c, "the same with a capturing progress lambda");
    // A callback returning nothing never cancels either.
    nart::planner r = cxx_planner(storage_c, m);
    s = U(r.plan(run, [&](std::uint64_t, std::uint64_t) { calls++; }));
    CHECK(s == NART_BUDGET_REACHED);
    same_as_c(r, c, "the same with a void progress lambda");
    nart_planner_deinit(c);
    std::printf("ok   environment A: J, paths, waypoints and metrics equal the C API's\n");
}

void test_errors() {
    // A bad number: nart_planner_build names it; the error carries the status
    // and the message read at the failing call.
    nart_mission_config m = env_a();
    m.cell_m = -5.0f;
    nart_planner *c = nullptr;
    CHECK(nart_planner_init(c_memory, sizeof c_memory, &m, &c) == NART_OK);
    nart_planner_add_uav(c);
    CHECK(nart_planner_build(c) == NART_OUT_OF_RANGE);
    char cmsg[NART_ERROR_CAPACITY] = "";
    CHECK(nart_planner_last_error(c, cmsg, sizeof cmsg) == NART_OK);
    CHECK(std::strstr(cmsg, "cell_m") != nullptr);
    nart_planner_deinit(c);

    nart::planner p = U(nart::planner::init(storage_a.bytes(), m));
    U(p.add_uav());
    EXPECT_ERR(p.build(), NART_OUT_OF_RANGE, "cell_m");
    EXPECT_ERR(p.build(), NART_OUT_OF_RANGE, cmsg);  // the C API's very message
    // Captured at the call: a later successful call clears the planner's
    // message, not the error's.
#if defined(NART_HPP_NO_EXCEPTIONS)
    nart::result<void> r = p.build();
    CHECK(!r && r.status() == NART_OUT_OF_RANGE);
    CHECK(std::strcmp(r.error().function(), "nart_planner_build") == 0);
    U(p.set_poc_uniform(0.5f));
    char now[NART_ERROR_CAPACITY] = "x";
    CHECK(std::strcmp(p.last_error(now), "") == 0);
    CHECK(std::strcmp(r.error().message(), cmsg) == 0);
#else
    try {
        p.build();
        CHECK(!"build did not throw");
    } catch (const nart::error &e) {
        U(p.set_poc_uniform(0.5f));
        char now[NART_ERROR_CAPACITY] = "x";
        CHECK(std::strcmp(p.last_error(now), "") == 0);
        CHECK(e.status() == NART_OUT_OF_RANGE && e.message() == cmsg);
        CHECK(std::strcmp(e.function(), "nart_planner_build") == 0);
        // what(): "nart_planner_build: <status text>: <message>".
        std::string want = std::string("nart_planner_build: ") + nart_status_str(NART_OUT_OF_RANGE) +
                           ": " + cmsg;
        CHECK(want == e.what());
        const std::runtime_error &base = e;
        CHECK(want == base.what());
    }
#endif
    // Other statuses: wrong state, index past the end, small buffer, unknown name.
    EXPECT_ERR(p.objective(), NART_WRONG_STATE, "");
    EXPECT_ERR(p.path_cells(0), NART_WRONG_STATE, "");
    EXPECT_ERR(p.plan(run_config(1, 100, 1)), NART_WRONG_STATE, "");
    EXPECT_ERR(p.set_radio_profile("no-such-radio"), NART_NOT_FOUND, "");
    EXPECT_ERR(nart::radio_profile("no-such-radio"), NART_NOT_FOUND, "");
    nart_radio_params radio = U(nart::radio_profile("lora-sf7"));
    nart_radio_params cradio;
    CHECK(nart_radio_profile("lora-sf7", &cradio) == NART_OK);
    CHECK(std::memcmp(&radio, &cradio, sizeof radio) == 0);
    p.reset();  // storage_a is free again
    p = cxx_planner(storage_a, env_a());
    U(p.plan(run_config(3, 3000, 1)));
    EXPECT_ERR(p.path_cells(3), NART_OUT_OF_RANGE, "");
    std::size_t len = U(p.path_length(0));
    std::uint16_t small[NART_MAX_STEPS];
    EXPECT_ERR(p.path_cells(0, nart::span<std::uint16_t>(small, len - 1)), NART_BUFFER_TOO_SMALL, "");
    CHECK(U(p.path_cells(0, nart::span<std::uint16_t>(small, len))).size() == len);
    EXPECT_ERR(p.set_weights(2e6f, 0.0f), NART_OUT_OF_RANGE, "");

    // Caller memory checked before the C call: too small, misaligned, NULL.
    nart::span<unsigned char> all = storage_b.bytes();
    EXPECT_ERR(nart::planner::init(all.first(nart_planner_size() - 1), env_a()),
               NART_BUFFER_TOO_SMALL, "smaller than nart_planner_size()");
    EXPECT_ERR(nart::planner::init(nart::span<unsigned char>(all.data() + 1, all.size() - 1), env_a()),
               NART_BAD_ALIGNMENT, "aligned");
    EXPECT_ERR(nart::planner::init(nart::span<unsigned char>(), env_a()), NART_NULL_POINTER, "NULL");
    nart_mission_config bad_enum = env_a();
    bad_enum.cooperation.use_case = 77;
    EXPECT_ERR(nart::planner::init(all, bad_enum), NART_INVALID_ARGUMENT, "");
    nart::span<unsigned char> sc = scratch_storage.bytes();
    EXPECT_ERR(nart::replan_scratch::init(sc.first(nart_replan_scratch_size() - 1)),
               NART_BUFFER_TOO_SMALL, "nart_replan_scratch_size()");
    EXPECT_ERR(nart::replan_scratch::init(nart::span<unsigned char>(sc.data() + 1, sc.size() - 1)),
               NART_BAD_ALIGNMENT, "aligned");
    const std::uint8_t junk[4] = {1, 2, 3, 4};
    EXPECT_ERR(nart::message_kind(junk), NART_BAD_MESSAGE, "");  // bad magic
    std::printf("ok   errors carry the status and the message of the failing call\n");
}

void test_move() {
    nart::planner a = cxx_planner(storage_a, env_a());
    nart_planner *handle = a.get();
    nart::planner b(std::move(a));
    CHECK(!a && a.get() == nullptr && b && b.get() == handle);
    EXPECT_ERR(a.build(), NART_NULL_POINTER, "");  // a moved-from planner is empty
    U(b.plan(run_config(5, 2000, 1)));
    // Move-assigning over a live planner ends it: its memory can be reused.
    nart::planner c = cxx_planner(storage_c, env_a());
    c = std::move(b);
    CHECK(!b && c.get() == handle);
    nart::planner again = cxx_planner(storage_c, env_a());  // storage_c is free again
    CHECK(static_cast<bool>(again));
    U(c.objective());
    c.reset();
    CHECK(!c);
    nart::planner reused = cxx_planner(storage_a, env_a());  // storage_a is free again
    CHECK(static_cast<bool>(reused));
    nart::replan_scratch s1 = U(nart::replan_scratch::init(scratch_storage.bytes()));
    nart::replan_scratch s2(std::move(s1));
    CHECK(!s1 && s2);
    s2.reset();
    nart::replan_scratch s3 = U(nart::replan_scratch::init(scratch_storage.bytes()));
    CHECK(static_cast<bool>(s3));
    std::printf("ok   moves transfer ownership; the destructor and reset() end the planner\n");
}

void test_progress() {
    nart_mission_config m = env_a();
    nart_plan_config run = run_config(9, 200000, 4);
    // Reference: the C API with a callback cancelling at its second call.
    nart_planner *c = c_planner(m);
    std::uint64_t c_calls = 0;
    nart_progress_fn cancel_second = [](void *user, std::uint64_t, std::uint64_t) -> std::int32_t {
        return ++*static_cast<std::uint64_t *>(user) < 2 ? 1 : 0;
    };
    CHECK(nart_plan(c, &run, cancel_second, &c_calls) == NART_CANCELLED);
    CHECK(c_calls == 2);

    // The wrapper with a capturing lambda doing the same.
    nart::planner p = cxx_planner(storage_a, m);
    std::uint64_t calls = 0;
    nart_status s = U(p.plan(run, [&calls](std::uint64_t, std::uint64_t) { return ++calls < 2; }));
    CHECK(s == NART_CANCELLED && calls == 2);
    same_as_c(p, c, "cancelled at the second progress call");

#if NART_HPP_HAS_EXCEPTIONS
    // A lambda that throws at its second call: the run stops there (as if
    // cancelled), the exception comes out of plan() after nart_plan returned,
    // and the planner holds the best plan so far, the cancelled run's.
    struct stop : std::runtime_error {
        stop() : std::runtime_error("stop planning") {}
    };
    nart::planner q = cxx_planner(storage_b, m);
    calls = 0;
    bool caught = false;
    try {
        q.plan(run, [&calls](std::uint64_t, std::uint64_t) -> bool {
            if (++calls == 2) throw stop();
            return true;
        });
    } catch (const stop &e) {
        caught = std::strcmp(e.what(), "stop planning") == 0;
    }
    CHECK(caught && calls == 2);
    same_as_c(q, c, "a progress lambda that threw at its second call");
    // Any type is rethrown as is (not wrapped in nart::error).
    calls = 0;
    caught = false;
    try {
        q.plan(run, [&calls](std::uint64_t, std::uint64_t) -> bool {
            calls++;
            throw 42;
        });
    } catch (int v) {
        caught = v == 42;
    }
    CHECK(caught && calls == 1);
    std::printf("ok   a throwing progress lambda cancels the plan; its exception is rethrown\n");
#else
    std::printf("ok   a cancelling progress lambda (no exceptions in this build)\n");
#endif
    nart_planner_deinit(c);
}

void test_messages() {
    nart::planner a = cxx_planner(storage_a, env_a());
    U(a.plan(run_config(7, 5000, 2)));
    static std::uint8_t buf[NART_MESSAGE_MAX_BYTES];
    nart::span<std::uint8_t> msg = U(a.encode_plan(buf));
    CHECK(msg.data() == buf && msg.size() > 0 && msg.size() <= NART_PLAN_MAX_BYTES);
    CHECK(U(nart::message_kind(msg)) == NART_MESSAGE_KIND_PLAN);
    EXPECT_ERR(a.encode_plan(nart::span<std::uint8_t>(buf, 3)), NART_BUFFER_TOO_SMALL, "");
    nart::planner b = cxx_planner(storage_b, env_a());
    U(b.load_plan(msg));
    nart_objective oa = U(a.objective()), ob = U(b.objective());
    CHECK(bits(oa.j) == bits(ob.j));
    for (std::size_t u = 0; u < 3; u++) {
        nart::cell_path pa = U(a.path_cells(u)), pb = U(b.path_cells(u));
        CHECK(pa.size() == pb.size() && std::memcmp(pa.data(), pb.data(), pa.size() * 2) == 0);
    }
    nart::span<std::uint8_t> mission = U(a.encode_mission(false, buf));
    CHECK(U(nart::message_kind(mission)) == NART_MESSAGE_KIND_MISSION);
    EXPECT_ERR(b.load_plan(mission), NART_WRONG_KIND, "");
    U(b.load_mission(mission));
    U(a.evaluate());
    nart::span<std::uint8_t> k = U(a.encode_knowledge(0, 10, 10, 10, buf));
    CHECK(U(nart::message_kind(k)) == NART_MESSAGE_KIND_KNOWLEDGE);
    U(b.merge_knowledge(1, k));
    std::printf("ok   plan, mission and knowledge messages between two wrapped planners\n");
}

// Replanning at s0 = 30 (as tests/c/replan.c): the wrapper's new plan is the C API's.
void test_replan() {
    const std::uint16_t s0 = 30;
    nart_mission_config m = env_a();
    nart_plan_config run = run_config(7, 6000, 3), rrun = run_config(11, 4000, 3);
    nart_planner *c = c_planner(m);
    CHECK(nart_plan(c, &run, nullptr, nullptr) == NART_BUDGET_REACHED);
    nart::planner p = cxx_planner(storage_a, m);
    CHECK(U(p.plan(run)) == NART_BUDGET_REACHED);

    nart_uav_state st[3], cst[3];
    nart_last_exchange lx[3];
    for (std::size_t u = 0; u < 3; u++) {
        st[u] = U(p.uav_state_at(u, s0));
        CHECK(nart_uav_state_at(c, u, s0, &cst[u]) == NART_OK);
        CHECK(st[u].cell == cst[u].cell && st[u].heading == cst[u].heading &&
              bits(st[u].energy) == bits(cst[u].energy) && st[u].flying == 1);
        lx[u].etd = s0;
        lx[u].relay = s0;
    }
    EXPECT_ERR(p.uav_state_at(3, s0), NART_OUT_OF_RANGE, "");
    // The getters and helpers: what the configuration says, and the all-meet
    // rendezvous equal to the C API's.
    nart_mission_info info = U(p.mission_info());
    CHECK(info.width == m.width && info.height == m.height && info.cell_m == m.cell_m);
    CHECK(info.energy_budget == m.energy_budget && info.n_uavs == 3);
    CHECK(U(p.agent_kind(0)) == NART_AGENT_UAV);
    EXPECT_ERR(p.agent_kind(info.n_agents), NART_OUT_OF_RANGE, "");
    nart_uav_state fs = U(p.uav_state_from_cell(1, 2, 270.0f, 3.0f));
    CHECK(fs.cell == 2 * m.width + 1 && fs.heading == 6 && fs.energy == 3.0f);
    fs = U(p.uav_state_from_position(1.5f * m.cell_m, 0.5f * m.cell_m, 44.0f, 3.0f));
    CHECK(fs.cell == 1 && fs.heading == 1);
    {
        nart_uav_state ms[3];
        nart_last_exchange ml[NART_MAX_AGENTS];
        static std::uint16_t mv[NART_MAX_CELLS], cv[NART_MAX_CELLS];
        nart_uav_state cs[3];
        nart_last_exchange cl[NART_MAX_AGENTS];
        nart_rendezvous crv;
        std::size_t na = info.n_agents, nc = info.n_cells;
        nart_rendezvous mrv = U(p.rendezvous_all_meet(s0, nart::span<nart_uav_state>(ms, 3),
                                                      nart::span<nart_last_exchange>(ml, na),
                                                      nart::span<std::uint16_t>(mv, nc)));
        CHECK(nart_planner_rendezvous_all_meet(c, s0, cs, 3, cl, na, cv, nc, &crv) == NART_OK);
        CHECK(mrv.s0 == s0 && mrv.states == ms && mrv.n_visits == nc);
        CHECK(std::memcmp(mv, cv, nc * sizeof mv[0]) == 0);
        for (std::size_t u = 0; u < 3; u++) {
            CHECK(ms[u].cell == st[u].cell && ms[u].heading == st[u].heading);
        }
    }
    U(p.knowledge_at(s0));
    CHECK(nart_planner_knowledge_at(c, s0) == NART_OK);
    nart_rendezvous rv = nart::rendezvous_default();
    rv.s0 = s0;
    rv.states = st;
    rv.n_states = 3;
    rv.last_exchange = lx;
    rv.n_last_exchange = 3;
    rv.knowledge_agent = 0;

    nart_replan_scratch *csc = nullptr;
    CHECK(nart_replan_scratch_init(c_scratch_memory, sizeof c_scratch_memory, &csc) == NART_OK);
    nart_replan_result cr;
    nart_status cs = nart_replan(c, csc, &rv, &rrun, nullptr, nullptr, &cr);
    CHECK(nart::is_ok(cs));

    nart::replan_scratch sc = U(nart::replan_scratch::init(scratch_storage.bytes()));
    std::uint64_t calls = 0;
    nart_replan_result r = U(p.replan(sc, rv, rrun, [&](std::uint64_t, std::uint64_t) {
        calls++;
        return true;
    }));
    CHECK(calls > 0);
    CHECK(bits(r.before.j) == bits(cr.before.j) && bits(r.after.j) == bits(cr.after.j) &&
          r.candidates == cr.candidates && r.repaired == cr.repaired);
    CHECK(r.after.j - r.after.penalty >= r.before.j - r.before.penalty);
    same_as_c(p, c, "replanned at s0 = 30 with agent 0's knowledge");
    nart_rendezvous bad = rv;
    bad.n_states = 2;
    EXPECT_ERR(p.replan(sc, bad, rrun), NART_INVALID_ARGUMENT, "");
    nart_replan_scratch_deinit(csc);
    nart_planner_deinit(c);
    std::printf("ok   replan through the wrapper equals the C API's\n");
}

#if defined(NART_HAS_HEAP)
void test_heap() {
    nart_mission_config m = env_a();
    nart_plan_config run = run_config(7, 20000, 15);
    nart_planner *c = c_planner(m);
    CHECK(nart_plan(c, &run, nullptr, nullptr) == NART_BUDGET_REACHED);
    nart::planner h = U(nart::planner::create(m));
    for (int i = 0; i < 3; i++) U(h.add_uav());
    U(h.build());
    U(h.plan(run));
    same_as_c(h, c, "a heap planner (nart_planner_new)");
    nart::planner moved = std::move(h);
    CHECK(!h && moved);
    nart_planner_deinit(c);
    std::printf("ok   heap planner (NART_HAS_HEAP): same plan, freed by the destructor\n");
}
#endif

}  // namespace


int main() {
    std::printf("nartplan.hpp tests, errors as %s\n", mode);
    test_types();
    test_plan_equals_c();
    test_errors();
    test_move();
    test_progress();
    test_messages();
    test_replan();
#if defined(NART_HAS_HEAP)
    test_heap();
#endif
    std::printf("%d checks, %d failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
