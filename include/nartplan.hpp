/*
 * nartplan: cooperative path planning for small UAV teams (SpArC-NARTs).
 * C++17 wrapper of the C interface (nartplan.h). Header-only: link
 * libnartplan as for C. SPDX-License-Identifier: MIT OR Apache-2.0
 *
 * Written by hand (nartplan.h is generated): it calls the C functions by
 * their documented names and adds
 *   - RAII owners of a planner and a replan scratch in caller memory
 *     (nart::planner::init, nart::replan_scratch::init, over a nart::span;
 *     nart::planner_storage / nart::replan_scratch_storage are static
 *     buffers that always fit), and of a heap planner where NART_HAS_HEAP
 *     is defined (nart::planner::create);
 *   - errors as exceptions (nart::error, a std::runtime_error carrying the
 *     status and the planner's message captured at the failing call), or,
 *     with NART_HPP_NO_EXCEPTIONS (defined automatically when the compiler
 *     has exceptions off, e.g. -fno-exceptions), as nart::result<T> values:
 *     every fallible function returns nart::ret<T>, which is T in the first
 *     design and nart::result<T> in the second;
 *   - readers of paths (cells, waypoints) sized by the C "needed length"
 *     protocol, into a caller span or a fixed-capacity nart::path_buffer;
 *   - progress callbacks from any callable (capturing lambdas included); an
 *     exception thrown by it never crosses into the library: it is caught,
 *     the run is cancelled, and it is rethrown once the C call has returned.
 *
 * Nothing here allocates, except nart::error's message (exception builds)
 * and nart::planner::create (the heap planner).
 */

#ifndef NARTPLAN_HPP
#define NARTPLAN_HPP

#if !defined(__cplusplus) || __cplusplus < 201703L
#if !defined(_MSVC_LANG) || _MSVC_LANG < 201703L
#error "nartplan.hpp needs C++17"
#endif
#endif

#include "nartplan.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

/** Whether the compiler has exceptions enabled (try/catch usable). */
#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || (defined(_MSC_VER) && defined(_CPPUNWIND))
#define NART_HPP_HAS_EXCEPTIONS 1
#else
#define NART_HPP_HAS_EXCEPTIONS 0
#endif

/* Without compiler exceptions, errors are result values. */
#if !NART_HPP_HAS_EXCEPTIONS && !defined(NART_HPP_NO_EXCEPTIONS)
#define NART_HPP_NO_EXCEPTIONS 1
#endif

#if NART_HPP_HAS_EXCEPTIONS
#include <exception>
#include <stdexcept>
#include <string>
#endif

/** The C++ face of libnartplan. */
namespace nart {

/**
 * A view of `size` contiguous `T`s at `data` (C++17 has no std::span).
 * Does not own them.
 */
template <class T>
class span {
  public:
    /** The empty view. */
    constexpr span() noexcept = default;
    /** `size` elements from `data`. */
    constexpr span(T *data, std::size_t size) noexcept : data_(data), size_(size) {}
    /** A whole array. */
    template <std::size_t N>
    constexpr span(T (&array)[N]) noexcept : data_(array), size_(N) {}
    /** Any contiguous container with `data()` and `size()` (std::vector, std::array, ...). */
    template <class C, class = std::enable_if_t<
                           !std::is_array<std::remove_reference_t<C>>::value &&
                           std::is_convertible<decltype(std::declval<C &>().data()), T *>::value>>
    constexpr span(C &&c) noexcept : data_(c.data()), size_(c.size()) {}
    /** A view of const elements from one of mutable ones. */
    template <class U, class = std::enable_if_t<std::is_convertible<U (*)[], T (*)[]>::value>>
    constexpr span(const span<U> &other) noexcept : data_(other.data()), size_(other.size()) {}

    /** First element (NULL when empty-constructed). */
    constexpr T *data() const noexcept { return data_; }
    /** Number of elements. */
    constexpr std::size_t size() const noexcept { return size_; }
    /** Size in bytes. */
    constexpr std::size_t size_bytes() const noexcept { return size_ * sizeof(T); }
    /** Whether there is no element. */
    constexpr bool empty() const noexcept { return size_ == 0; }
    /** Element `i` (`i < size()`, unchecked). */
    constexpr T &operator[](std::size_t i) const noexcept { return data_[i]; }
    /** Iterator to the first element. */
    constexpr T *begin() const noexcept { return data_; }
    /** Iterator past the last element. */
    constexpr T *end() const noexcept { return data_ + size_; }
    /** The first `n` elements (`n <= size()`). */
    constexpr span first(std::size_t n) const noexcept { return span(data_, n); }

  private:
    T *data_ = nullptr;
    std::size_t size_ = 0;
};

/**
 * Up to `N` elements held inline (no heap): what the path readers return.
 * Read it as a span (`data()`, `size()`, `begin()`, `end()`, `[]`).
 */
template <class T, std::size_t N>
class path_buffer {
  public:
    /** Capacity, elements. */
    static constexpr std::size_t capacity = N;
    /** First element. */
    T *data() noexcept { return items_; }
    /** First element. */
    const T *data() const noexcept { return items_; }
    /** Elements in use. */
    std::size_t size() const noexcept { return size_; }
    /** Whether no element is in use. */
    bool empty() const noexcept { return size_ == 0; }
    /** Element `i` (`i < size()`, unchecked). */
    const T &operator[](std::size_t i) const noexcept { return items_[i]; }
    /** Iterator to the first element. */
    const T *begin() const noexcept { return items_; }
    /** Iterator past the last element. */
    const T *end() const noexcept { return items_ + size_; }
    /** The elements in use as a span. */
    span<const T> view() const noexcept { return span<const T>(items_, size_); }
    /** Sets how many elements are in use (`n <= N`; the readers do). */
    void resize(std::size_t n) noexcept { size_ = n <= N ? n : N; }

  private:
    T items_[N] = {};
    std::size_t size_ = 0;
};

/** A path as cell indices (`y * width + x`), step 0 first. */
using cell_path = path_buffer<std::uint16_t, NART_MAX_STEPS>;
/** A path as waypoints (metres), step 0 first. */
using waypoint_path = path_buffer<nart_waypoint, NART_MAX_STEPS>;

/** Whether `s` is a success (`NART_OK`, `NART_BUDGET_REACHED`, `NART_CANCELLED`). */
inline bool is_ok(nart_status s) noexcept { return nart_status_is_ok(s) != 0; }

/** The static English description of `s` (never NULL). */
inline const char *status_str(nart_status s) noexcept { return nart_status_str(s); }

/** The library's version, "MAJOR.MINOR.PATCH". */
inline const char *version() noexcept { return nart_version(); }

/**
 * What went wrong in one call: its status, the C function that failed, and
 * the message (the planner's `nart_planner_last_error` read right after
 * the failing call, or the wrapper's own for checks it makes before calling
 * C), NUL-terminated, at most `NART_ERROR_CAPACITY` bytes. No heap.
 */
class error_info {
  public:
    /** No error (`NART_OK`). */
    error_info() noexcept = default;
    /** An error `status` of `function` with the message `message` (NULL: none). */
    error_info(nart_status status, const char *function, const char *message) noexcept
        : status_(status), function_(function != nullptr ? function : "") {
        set_message(message);
    }
    /** The status (`NART_OK` when there is no error). */
    nart_status status() const noexcept { return status_; }
    /** The C function that returned it (e.g. "nart_planner_build"). */
    const char *function() const noexcept { return function_; }
    /** The message naming the bad input ("" when the library gave none). */
    const char *message() const noexcept { return message_; }
    /** Writable message buffer (used while capturing it). */
    char *message_buffer() noexcept { return message_; }
    /** Replaces the message (truncated to `NART_ERROR_CAPACITY - 1` bytes). */
    void set_message(const char *m) noexcept {
        std::size_t n = m != nullptr ? std::strlen(m) : 0;
        if (n >= sizeof message_) n = sizeof message_ - 1;
        if (n != 0) std::memcpy(message_, m, n);
        message_[n] = '\0';
    }

  private:
    nart_status status_ = NART_OK;
    const char *function_ = "";
    char message_[NART_ERROR_CAPACITY] = {};
};

#if NART_HPP_HAS_EXCEPTIONS
/**
 * The exception a failing call throws (exception builds): the status, the
 * C function, and the planner's message captured at the failing call.
 * `what()` is "FUNCTION: STATUS_STR: MESSAGE".
 */
class error : public std::runtime_error {
  public:
    /** From what the call reported. */
    explicit error(const error_info &info)
        : std::runtime_error(describe(info)), status_(info.status()), function_(info.function()),
          message_(info.message()) {}
    /** The status the C function returned. */
    nart_status status() const noexcept { return status_; }
    /** The C function that returned it. */
    const char *function() const noexcept { return function_; }
    /** The planner's message at the failing call ("" if none). */
    const std::string &message() const noexcept { return message_; }

  private:
    static std::string describe(const error_info &info) {
        std::string s = info.function();
        s += ": ";
        s += nart_status_str(info.status());
        if (info.message()[0] != '\0') {
            s += ": ";
            s += info.message();
        }
        return s;
    }
    nart_status status_;
    const char *function_;
    std::string message_;
};
#endif

/**
 * A value or an error (no-exception builds; usable in any build): test it
 * with `ok()` / `operator bool`, then read `value()` or `error()`.
 * Reading `value()` of an error is a bug (it returns a default `T`).
 */
template <class T>
class result {
  public:
    /** A success holding `v`. */
    result(T v) noexcept(std::is_nothrow_move_constructible<T>::value)
        : value_(std::move(v)), ok_(true) {}
    /** A failure. */
    result(const error_info &e) noexcept(std::is_nothrow_default_constructible<T>::value)
        : value_(), error_(e), ok_(false) {}
    /** Whether the call succeeded. */
    bool ok() const noexcept { return ok_; }
    /** Whether the call succeeded. */
    explicit operator bool() const noexcept { return ok_; }
    /** The value (only meaningful if `ok()`). */
    T &value() & noexcept { return value_; }
    /** The value (only meaningful if `ok()`). */
    const T &value() const & noexcept { return value_; }
    /** The value, moved out (only meaningful if `ok()`). */
    T &&value() && noexcept { return std::move(value_); }
    /** The error (status `NART_OK` when `ok()`). */
    const error_info &error() const noexcept { return error_; }
    /** Shorthand for `error().status()` (`NART_OK` when `ok()`). */
    nart_status status() const noexcept { return error_.status(); }

  private:
    T value_;
    error_info error_;
    bool ok_;
};

/** The result of a call that returns nothing. */
template <>
class result<void> {
  public:
    /** A success. */
    result() noexcept = default;
    /** A failure. */
    result(const error_info &e) noexcept : error_(e), ok_(false) {}
    /** Whether the call succeeded. */
    bool ok() const noexcept { return ok_; }
    /** Whether the call succeeded. */
    explicit operator bool() const noexcept { return ok_; }
    /** Does nothing (symmetry with `result<T>::value`). */
    void value() const noexcept {}
    /** The error (status `NART_OK` when `ok()`). */
    const error_info &error() const noexcept { return error_; }
    /** Shorthand for `error().status()`. */
    nart_status status() const noexcept { return error_.status(); }

  private:
    error_info error_;
    bool ok_ = true;
};

#if defined(NART_HPP_NO_EXCEPTIONS)
/** What a fallible function returns: `result<T>` (NART_HPP_NO_EXCEPTIONS). */
template <class T>
using ret = result<T>;
#else
/** What a fallible function returns: `T` itself, errors thrown as `nart::error`. */
template <class T>
using ret = T;
#endif

namespace detail {

/** Fills `e` for a failed call, reading the planner's message now (if any). */
inline error_info capture(const nart_planner *p, nart_status s, const char *function) noexcept {
    error_info e(s, function, nullptr);
    if (p != nullptr) {
        // NART_BUFFER_TOO_SMALL would still leave truncated, NUL-terminated text.
        nart_status r = nart_planner_last_error(p, e.message_buffer(), NART_ERROR_CAPACITY);
        if (r != NART_OK && r != NART_BUFFER_TOO_SMALL) e.set_message(nullptr);
    }
    return e;
}

/** Turns a failure into the build's error form: thrown or returned. */
template <class T>
inline ret<T> fail(const error_info &e) {
#if defined(NART_HPP_NO_EXCEPTIONS)
    return result<T>(e);
#else
    throw error(e);
#endif
}

/** `v` on success of `s`, the error otherwise. */
template <class T>
inline ret<T> value_or_fail(const nart_planner *p, nart_status s, const char *function, T v) {
    if (!is_ok(s)) return fail<T>(capture(p, s, function));
    return v;
}

/** Nothing on success of `s`, the error otherwise. */
inline ret<void> check(const nart_planner *p, nart_status s, const char *function) {
    if (!is_ok(s)) return fail<void>(capture(p, s, function));
    return ret<void>();
}

/** Whether `mem` is aligned to `align` (a power of two). */
inline bool aligned(const void *mem, std::size_t align) noexcept {
    return align != 0 && (reinterpret_cast<std::uintptr_t>(mem) & (align - 1)) == 0;
}

/** Checks caller memory against a size and an alignment before a C `_init`. */
inline error_info check_memory(span<unsigned char> mem, std::size_t need, std::size_t align,
                               const char *function, const char *what) noexcept {
    if (nart_capacity_set() != NART_CAPACITY_SET) {
        return error_info(NART_INVALID_ARGUMENT, function,
                          "the library's capacity set is not the header's (NART_CAPACITY_SMALL)");
    }
    if (mem.data() == nullptr) return error_info(NART_NULL_POINTER, function, "memory is NULL");
    if (mem.size() < need) {
        error_info e(NART_BUFFER_TOO_SMALL, function, nullptr);
        char *b = e.message_buffer();
        std::size_t n = 0;
        auto put = [&](const char *s) {
            while (*s != '\0' && n + 1 < NART_ERROR_CAPACITY) b[n++] = *s++;
        };
        auto put_num = [&](std::size_t v) {
            char digits[24];
            std::size_t k = 0;
            do {
                digits[k++] = static_cast<char>('0' + v % 10);
                v /= 10;
            } while (v != 0 && k < sizeof digits);
            while (k > 0 && n + 1 < NART_ERROR_CAPACITY) b[n++] = digits[--k];
        };
        put("memory of ");
        put_num(mem.size());
        put(" bytes is smaller than ");
        put(what);
        put("_size() = ");
        put_num(need);
        b[n] = '\0';
        return e;
    }
    if (!aligned(mem.data(), align)) {
        return error_info(NART_BAD_ALIGNMENT, function,
                          "memory is not aligned to the library's _align()");
    }
    return error_info();
}

/** What a progress trampoline sees: the callable and a caught exception. */
template <class F>
struct progress_context {
    /** Watches `f`. */
    explicit progress_context(F *f) noexcept : callback(f) {}
    /** The caller's callable. */
    F *callback;
#if NART_HPP_HAS_EXCEPTIONS
    /** What it threw, if it did. */
    std::exception_ptr caught;
#endif
};

/**
 * The C callback calling a C++ callable `F` with `(done, total)`: nonzero
 * (go on) if it returns true or nothing. Never lets an exception out: it
 * stores it and cancels.
 */
template <class F>
std::int32_t progress_trampoline(void *user, std::uint64_t done, std::uint64_t total) noexcept {
    auto *ctx = static_cast<progress_context<F> *>(user);
#if NART_HPP_HAS_EXCEPTIONS
    try {
#endif
        if constexpr (std::is_void<decltype((*ctx->callback)(done, total))>::value) {
            (*ctx->callback)(done, total);
            return 1;
        } else {
            return static_cast<bool>((*ctx->callback)(done, total)) ? 1 : 0;
        }
#if NART_HPP_HAS_EXCEPTIONS
    } catch (...) {
        ctx->caught = std::current_exception();
        return 0;
    }
#endif
}

/** Rethrows what a progress callback threw (after the C call returned). */
template <class F>
inline void rethrow_caught(progress_context<F> &ctx) {
#if NART_HPP_HAS_EXCEPTIONS
    if (ctx.caught) std::rethrow_exception(ctx.caught);
#else
    (void)ctx;
#endif
}

}  // namespace detail

/**
 * Static storage that always fits a planner: `NART_PLANNER_SIZE_MAX`
 * bytes aligned to `NART_PLANNER_ALIGN_MAX`. Pass `bytes()` to
 * `planner::init`. It must outlive the planner.
 */
struct planner_storage {
    /** The memory. */
    alignas(NART_PLANNER_ALIGN_MAX) unsigned char memory[NART_PLANNER_SIZE_MAX];
    /** The memory as a span. */
    span<unsigned char> bytes() noexcept { return span<unsigned char>(memory, sizeof memory); }
};

/**
 * Static storage that always fits a replan scratch:
 * `NART_REPLAN_SCRATCH_SIZE_MAX` bytes aligned to
 * `NART_REPLAN_SCRATCH_ALIGN_MAX`.
 */
struct replan_scratch_storage {
    /** The memory. */
    alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) unsigned char memory[NART_REPLAN_SCRATCH_SIZE_MAX];
    /** The memory as a span. */
    span<unsigned char> bytes() noexcept { return span<unsigned char>(memory, sizeof memory); }
};

/** The defaults of a mission (`nart_mission_config_default`). */
inline nart_mission_config mission_config_default() noexcept {
    nart_mission_config c;
    nart_mission_config_default(&c);
    return c;
}

/** The defaults of a planning run (`nart_plan_config_default`). */
inline nart_plan_config plan_config_default() noexcept {
    nart_plan_config c;
    nart_plan_config_default(&c);
    return c;
}

/** The defaults of a planning run with a budget of `budget` candidates and
 *  the CLI's chains for it (`nart_plan_config_for_budget`). */
inline nart_plan_config plan_config_for_budget(std::uint64_t budget) noexcept {
    nart_plan_config c;
    nart_plan_config_for_budget(budget, &c);
    return c;
}

/** The defaults of a rendezvous (`nart_rendezvous_default`). */
inline nart_rendezvous rendezvous_default() noexcept {
    nart_rendezvous r;
    nart_rendezvous_default(&r);
    return r;
}

/** The built-in radio profile `name` (`nart_radio_profile`; NART_NOT_FOUND if unknown). */
inline ret<nart_radio_params> radio_profile(const char *name) {
    nart_radio_params r;
    nart_status s = nart_radio_profile(name, &r);
    return detail::value_or_fail(nullptr, s, "nart_radio_profile", r);
}

/** The kind of a received message (`NART_MESSAGE_KIND_*`), its envelope checked. */
inline ret<std::uint32_t> message_kind(span<const std::uint8_t> msg) {
    std::uint32_t kind = 0;
    nart_status s = nart_message_kind(msg.data(), msg.size(), &kind);
    return detail::value_or_fail(nullptr, s, "nart_message_kind", kind);
}

/**
 * The replan's working memory in caller storage (`nart_replan_scratch_*`),
 * deinitialised by the destructor. Movable, not copyable.
 */
class replan_scratch {
  public:
    /** No scratch (what a moved-from object holds). */
    replan_scratch() noexcept = default;
    /**
     * Initialises a scratch in `mem` (at least `nart_replan_scratch_size()`
     * bytes aligned to `nart_replan_scratch_align()`, checked here first:
     * `NART_BUFFER_TOO_SMALL`, `NART_BAD_ALIGNMENT`). `mem` must outlive it.
     */
    static ret<replan_scratch> init(span<unsigned char> mem) {
        error_info e = detail::check_memory(mem, nart_replan_scratch_size(),
                                            nart_replan_scratch_align(),
                                            "nart_replan_scratch_init", "nart_replan_scratch");
        if (e.status() != NART_OK) return detail::fail<replan_scratch>(e);
        nart_replan_scratch *s = nullptr;
        nart_status st = nart_replan_scratch_init(mem.data(), mem.size(), &s);
        if (st != NART_OK) return detail::fail<replan_scratch>(
            detail::capture(nullptr, st, "nart_replan_scratch_init"));
        return replan_scratch(s);
    }
    /** Ends the scratch (`reset()`). */
    ~replan_scratch() { reset(); }
    replan_scratch(const replan_scratch &) = delete;
    replan_scratch &operator=(const replan_scratch &) = delete;
    /** Takes `other`'s scratch; `other` is left empty. */
    replan_scratch(replan_scratch &&other) noexcept : s_(std::exchange(other.s_, nullptr)) {}
    /** Ends this scratch, then takes `other`'s. */
    replan_scratch &operator=(replan_scratch &&other) noexcept {
        if (this != &other) {
            reset();
            s_ = std::exchange(other.s_, nullptr);
        }
        return *this;
    }
    /** Ends the scratch now (its memory is the caller's again). */
    void reset() noexcept {
        if (s_ != nullptr) nart_replan_scratch_deinit(s_);
        s_ = nullptr;
    }
    /** The C handle (NULL if empty). */
    nart_replan_scratch *get() const noexcept { return s_; }
    /** Whether it holds a scratch. */
    explicit operator bool() const noexcept { return s_ != nullptr; }

  private:
    explicit replan_scratch(nart_replan_scratch *s) noexcept : s_(s) {}
    nart_replan_scratch *s_ = nullptr;
};

/**
 * A planner (`nart_planner`), in caller memory (`init`) or on the heap
 * (`create`, where `NART_HAS_HEAP` is defined), ended by the destructor
 * (`nart_planner_deinit` / `nart_planner_free`). Movable, not copyable.
 * Each method calls the C function of the same name (documented in
 * nartplan.h) and reports its errors as the build's error form.
 */
class planner {
  public:
    /** No planner (what a moved-from object holds). */
    planner() noexcept = default;

    /**
     * Initialises a planner for `cfg` in `mem` (at least
     * `nart_planner_size()` bytes aligned to `nart_planner_align()`, checked
     * here first: `NART_BUFFER_TOO_SMALL`, `NART_BAD_ALIGNMENT`; also the
     * header's capacity set against the library's). `mem` must outlive it.
     */
    static ret<planner> init(span<unsigned char> mem, const nart_mission_config &cfg) {
        error_info e = detail::check_memory(mem, nart_planner_size(), nart_planner_align(),
                                            "nart_planner_init", "nart_planner");
        if (e.status() != NART_OK) return detail::fail<planner>(e);
        nart_planner *p = nullptr;
        nart_status s = nart_planner_init(mem.data(), mem.size(), &cfg, &p);
        if (s != NART_OK) return detail::fail<planner>(detail::capture(nullptr, s, "nart_planner_init"));
        return planner(p, false);
    }

#if defined(NART_HAS_HEAP)
    /** Allocates a planner for `cfg` on the heap (`nart_planner_new`; hosted builds). */
    static ret<planner> create(const nart_mission_config &cfg) {
        if (nart_capacity_set() != NART_CAPACITY_SET) {
            return detail::fail<planner>(error_info(
                NART_INVALID_ARGUMENT, "nart_planner_new",
                "the library's capacity set is not the header's (NART_CAPACITY_SMALL)"));
        }
        nart_planner *p = nullptr;
        nart_status s = nart_planner_new(&cfg, &p);
        if (s != NART_OK) return detail::fail<planner>(detail::capture(nullptr, s, "nart_planner_new"));
        return planner(p, true);
    }
#endif

    /** Ends the planner (`reset()`). */
    ~planner() { reset(); }
    planner(const planner &) = delete;
    planner &operator=(const planner &) = delete;
    /** Takes `other`'s planner; `other` is left empty. */
    planner(planner &&other) noexcept
        : p_(std::exchange(other.p_, nullptr)), heap_(std::exchange(other.heap_, false)) {}
    /** Ends this planner, then takes `other`'s. */
    planner &operator=(planner &&other) noexcept {
        if (this != &other) {
            reset();
            p_ = std::exchange(other.p_, nullptr);
            heap_ = std::exchange(other.heap_, false);
        }
        return *this;
    }

    /** Ends the planner now (`_deinit` or `_free`); afterwards it is empty. */
    void reset() noexcept {
        if (p_ != nullptr) {
#if defined(NART_HAS_HEAP)
            if (heap_) {
                nart_planner_free(p_);
            } else {
                nart_planner_deinit(p_);
            }
#else
            nart_planner_deinit(p_);
#endif
        }
        p_ = nullptr;
        heap_ = false;
    }

    /** The C handle (NULL if empty), for C functions this class does not wrap. */
    nart_planner *get() const noexcept { return p_; }
    /** Whether it holds a planner. */
    explicit operator bool() const noexcept { return p_ != nullptr; }

    /**
     * The planner's last error message ("" after a success) into `buf`;
     * returns `buf`. Errors reported by this class already carry theirs.
     */
    const char *last_error(span<char> buf) const noexcept {
        if (buf.empty()) return "";
        buf[0] = '\0';
        nart_planner_last_error(p_, buf.data(), buf.size());
        return buf.data();
    }

    // --- Mission settings (back to "configuring") ---------------------------

    /** `nart_planner_set_valid_mask`: one 0/1 per cell. */
    ret<void> set_valid_mask(span<const std::uint8_t> mask) {
        return check(nart_planner_set_valid_mask(p_, mask.data(), mask.size()),
                     "nart_planner_set_valid_mask");
    }
    /** `nart_planner_clear_valid_mask`. */
    ret<void> clear_valid_mask() {
        return check(nart_planner_clear_valid_mask(p_), "nart_planner_clear_valid_mask");
    }
    /** `nart_planner_set_poc_uniform`: `total` in [0, 1]. */
    ret<void> set_poc_uniform(float total) {
        return check(nart_planner_set_poc_uniform(p_, total), "nart_planner_set_poc_uniform");
    }
    /** `nart_planner_set_poc_map`: one value per cell; `total < 0` keeps them. */
    ret<void> set_poc_map(span<const float> values, float total) {
        return check(nart_planner_set_poc_map(p_, values.data(), values.size(), total),
                     "nart_planner_set_poc_map");
    }
    /** `nart_planner_set_poc_gaussians`. */
    ret<void> set_poc_gaussians(span<const nart_gaussian> components, float total) {
        return check(
            nart_planner_set_poc_gaussians(p_, components.data(), components.size(), total),
            "nart_planner_set_poc_gaussians");
    }
    /** `nart_planner_set_radio`. */
    ret<void> set_radio(const nart_radio_params &radio) {
        return check(nart_planner_set_radio(p_, &radio), "nart_planner_set_radio");
    }
    /** `nart_planner_set_radio_profile`. */
    ret<void> set_radio_profile(const char *name) {
        return check(nart_planner_set_radio_profile(p_, name), "nart_planner_set_radio_profile");
    }
    /** `nart_planner_set_cooperation`. */
    ret<void> set_cooperation(const nart_cooperation_config &c) {
        return check(nart_planner_set_cooperation(p_, &c), "nart_planner_set_cooperation");
    }
    /** `nart_planner_set_use_case` (`NART_USE_CASE_*`). */
    ret<void> set_use_case(nart_use_case use_case) {
        return check(nart_planner_set_use_case(p_, use_case), "nart_planner_set_use_case");
    }
    /** `nart_planner_set_weights`. */
    ret<void> set_weights(float w1, float w2) {
        return check(nart_planner_set_weights(p_, w1, w2), "nart_planner_set_weights");
    }
    /** `nart_planner_set_role_based`. */
    ret<void> set_role_based(bool on) {
        return check(nart_planner_set_role_based(p_, on ? 1u : 0u), "nart_planner_set_role_based");
    }
    /** `nart_planner_set_reward` (`NART_REWARD_*`). */
    ret<void> set_reward(nart_reward reward) {
        return check(nart_planner_set_reward(p_, reward), "nart_planner_set_reward");
    }
    /** `nart_planner_add_agent`. */
    ret<void> add_agent(const nart_agent_spec &spec) {
        return check(nart_planner_add_agent(p_, &spec), "nart_planner_add_agent");
    }
    /** `nart_planner_add_uav`: a UAV whose start the planner chooses. */
    ret<void> add_uav() { return check(nart_planner_add_uav(p_), "nart_planner_add_uav"); }
    /** `nart_planner_add_uav_at`: a UAV starting at cell `(x, y)`. */
    ret<void> add_uav_at(std::int32_t x, std::int32_t y) {
        return check(nart_planner_add_uav_at(p_, x, y), "nart_planner_add_uav_at");
    }
    /** `nart_planner_add_static_entity` at cell `(x, y)`. */
    ret<void> add_static_entity(std::int32_t x, std::int32_t y) {
        return check(nart_planner_add_static_entity(p_, x, y), "nart_planner_add_static_entity");
    }
    /** `nart_planner_add_mobile_entity`. */
    ret<void> add_mobile_entity() {
        return check(nart_planner_add_mobile_entity(p_), "nart_planner_add_mobile_entity");
    }
    /** `nart_planner_clear_agents`. */
    ret<void> clear_agents() {
        return check(nart_planner_clear_agents(p_), "nart_planner_clear_agents");
    }
    /** `nart_planner_add_aoi_vertex` `(x, y)`, cells. */
    ret<void> add_aoi_vertex(std::int32_t x, std::int32_t y) {
        return check(nart_planner_add_aoi_vertex(p_, x, y), "nart_planner_add_aoi_vertex");
    }
    /** `nart_planner_clear_aoi`. */
    ret<void> clear_aoi() { return check(nart_planner_clear_aoi(p_), "nart_planner_clear_aoi"); }
    /** `nart_planner_build`: validates and builds the mission. */
    ret<void> build() { return check(nart_planner_build(p_), "nart_planner_build"); }

    // --- Planning -------------------------------------------------------------

    /**
     * `nart_plan` without a callback. Returns the success status:
     * `NART_OK`, `NART_BUDGET_REACHED` or `NART_CANCELLED`.
     */
    ret<nart_status> plan(const nart_plan_config &cfg) {
        nart_status s = nart_plan(p_, &cfg, nullptr, nullptr);
        return value_or_fail(s, "nart_plan", s);
    }

    /**
     * `nart_plan` with a progress callable `progress(done, total)` (both
     * `std::uint64_t`, candidates) returning true to go on and false to
     * cancel (or nothing: never cancels). Lambdas may capture. If it
     * throws, the run is cancelled (the plan is the valid best so far, as
     * for `NART_CANCELLED`) and the exception is rethrown here once
     * `nart_plan` has returned. It must not call this planner.
     */
    template <class F>
    ret<nart_status> plan(const nart_plan_config &cfg, F &&progress) {
        using Fn = std::remove_reference_t<F>;
        detail::progress_context<Fn> ctx(&progress);
        nart_status s = nart_plan(p_, &cfg, &detail::progress_trampoline<Fn>, &ctx);
        detail::rethrow_caught(ctx);
        return value_or_fail(s, "nart_plan", s);
    }

    /**
     * `nart_set_plan`: `lens.size()` paths, path `i` the next `lens[i]`
     * values of `cells`.
     */
    ret<void> set_plan(span<const std::uint16_t> cells, span<const std::size_t> lens) {
        return check(nart_set_plan(p_, cells.data(), lens.data(), lens.size()), "nart_set_plan");
    }

    // --- Reading the plan -----------------------------------------------------

    /** `nart_planner_uav_count`. */
    ret<std::size_t> uav_count() const {
        std::size_t n = 0;
        nart_status s = nart_planner_uav_count(p_, &n);
        return value_or_fail(s, "nart_planner_uav_count", n);
    }
    /** `nart_planner_objective` of the current plan. */
    ret<nart_objective> objective() const {
        nart_objective o{};
        nart_status s = nart_planner_objective(p_, &o);
        return value_or_fail(s, "nart_planner_objective", o);
    }
    /** Cells in UAV `uav`'s path (`nart_path_cells` with no buffer). */
    ret<std::size_t> path_length(std::size_t uav) const {
        std::size_t len = 0;
        nart_status s = nart_path_cells(p_, uav, nullptr, 0, &len);
        if (s == NART_BUFFER_TOO_SMALL || s == NART_OK) return len;
        return fail<std::size_t>(s, "nart_path_cells");
    }
    /**
     * UAV `uav`'s path as cell indices into `buf`; returns the part written.
     * `NART_BUFFER_TOO_SMALL` if `buf` is shorter than `path_length(uav)`.
     */
    ret<span<std::uint16_t>> path_cells(std::size_t uav, span<std::uint16_t> buf) const {
        std::size_t len = 0;
        nart_status s = nart_path_cells(p_, uav, buf.data(), buf.size(), &len);
        return value_or_fail(s, "nart_path_cells", buf.first(len));
    }
    /** UAV `uav`'s path as cell indices, asked for its length first. No heap. */
    ret<cell_path> path_cells(std::size_t uav) const {
        return read_path<cell_path>(
            uav,
            [](const nart_planner *p, std::size_t u, std::uint16_t *b, std::size_t c, std::size_t *l) {
                return nart_path_cells(p, u, b, c, l);
            },
            "nart_path_cells");
    }
    /** UAV `uav`'s path as waypoints into `buf`; returns the part written. */
    ret<span<nart_waypoint>> path_waypoints(std::size_t uav, span<nart_waypoint> buf) const {
        std::size_t len = 0;
        nart_status s = nart_path_waypoints(p_, uav, buf.data(), buf.size(), &len);
        return value_or_fail(s, "nart_path_waypoints", buf.first(len));
    }
    /** UAV `uav`'s path as waypoints, asked for its length first. No heap. */
    ret<waypoint_path> path_waypoints(std::size_t uav) const {
        return read_path<waypoint_path>(
            uav,
            [](const nart_planner *p, std::size_t u, nart_waypoint *b, std::size_t c, std::size_t *l) {
                return nart_path_waypoints(p, u, b, c, l);
            },
            "nart_path_waypoints");
    }
    /** `nart_evaluate`: every metric of the current plan. */
    ret<nart_metrics> evaluate() {
        nart_metrics m{};
        nart_status s = nart_evaluate(p_, &m);
        return value_or_fail(s, "nart_evaluate", m);
    }

    // --- Messages ---------------------------------------------------------------

    /** `nart_planner_encode_mission` into `out` (compact: quantised POC); returns the bytes written. */
    ret<span<std::uint8_t>> encode_mission(bool compact, span<std::uint8_t> out) const {
        std::size_t len = 0;
        nart_status s = nart_planner_encode_mission(p_, compact ? 1u : 0u, out.data(), out.size(), &len);
        return value_or_fail(s, "nart_planner_encode_mission", out.first(len));
    }
    /** `nart_planner_load_mission`. */
    ret<void> load_mission(span<const std::uint8_t> msg) {
        return check(nart_planner_load_mission(p_, msg.data(), msg.size()), "nart_planner_load_mission");
    }
    /** `nart_planner_encode_plan` into `out`; returns the bytes written. */
    ret<span<std::uint8_t>> encode_plan(span<std::uint8_t> out) const {
        std::size_t len = 0;
        nart_status s = nart_planner_encode_plan(p_, out.data(), out.size(), &len);
        return value_or_fail(s, "nart_planner_encode_plan", out.first(len));
    }
    /** `nart_planner_load_plan`. */
    ret<void> load_plan(span<const std::uint8_t> msg) {
        return check(nart_planner_load_plan(p_, msg.data(), msg.size()), "nart_planner_load_plan");
    }
    /** `nart_planner_encode_knowledge` of `agent` into `out`; returns the bytes written. */
    ret<span<std::uint8_t>> encode_knowledge(std::uint32_t agent, std::uint32_t step,
                                             std::uint32_t last_etd, std::uint32_t last_relay,
                                             span<std::uint8_t> out) {
        std::size_t len = 0;
        nart_status s = nart_planner_encode_knowledge(p_, agent, step, last_etd, last_relay,
                                                      out.data(), out.size(), &len);
        return value_or_fail(s, "nart_planner_encode_knowledge", out.first(len));
    }
    /** `nart_planner_merge_knowledge` into `agent`'s. */
    ret<void> merge_knowledge(std::uint32_t agent, span<const std::uint8_t> msg) {
        return check(nart_planner_merge_knowledge(p_, agent, msg.data(), msg.size()),
                     "nart_planner_merge_knowledge");
    }

    // --- Replanning ---------------------------------------------------------------

    /** `nart_planner_knowledge_at`. */
    ret<void> knowledge_at(std::uint16_t step) {
        return check(nart_planner_knowledge_at(p_, step), "nart_planner_knowledge_at");
    }
    /** `nart_uav_state_at`: UAV `uav`'s state at step `s0` on the current plan. */
    ret<nart_uav_state> uav_state_at(std::size_t uav, std::uint16_t s0) {
        nart_uav_state st{};
        nart_status s = nart_uav_state_at(p_, uav, s0, &st);
        return value_or_fail(s, "nart_uav_state_at", st);
    }
    /** `nart_planner_mission_info`: grid, `cell_m`, `dz`, `E0`, use case, counts. */
    ret<nart_mission_info> mission_info() const {
        nart_mission_info v{};
        nart_status s = nart_planner_mission_info(p_, &v);
        return value_or_fail(s, "nart_planner_mission_info", v);
    }
    /** `nart_planner_agent_kind`: `NART_AGENT_*` of agent `agent`. */
    ret<std::uint32_t> agent_kind(std::size_t agent) const {
        std::uint32_t k = 0;
        nart_status s = nart_planner_agent_kind(p_, agent, &k);
        return value_or_fail(s, "nart_planner_agent_kind", k);
    }
    /** `nart_uav_state_from_position`: metres in the mission frame, heading in
     *  degrees counter-clockwise from +x (NaN: none), energy left. */
    ret<nart_uav_state> uav_state_from_position(float x_m, float y_m, float heading_deg,
                                                float energy) const {
        nart_uav_state st{};
        nart_status s = nart_uav_state_from_position(p_, x_m, y_m, heading_deg, energy, &st);
        return value_or_fail(s, "nart_uav_state_from_position", st);
    }
    /** `nart_uav_state_from_cell`: as `uav_state_from_position`, from cell `(x, y)`. */
    ret<nart_uav_state> uav_state_from_cell(std::int32_t x, std::int32_t y, float heading_deg,
                                            float energy) const {
        nart_uav_state st{};
        nart_status s = nart_uav_state_from_cell(p_, x, y, heading_deg, energy, &st);
        return value_or_fail(s, "nart_uav_state_from_cell", st);
    }
    /** `nart_planner_rendezvous_all_meet`: fills `states` (one per UAV),
     *  `last_exchange` (one per agent) and `visits` (one per cell) for an
     *  all-meet rendezvous at `s0`; the result points at them. */
    ret<nart_rendezvous> rendezvous_all_meet(std::uint16_t s0, span<nart_uav_state> states,
                                             span<nart_last_exchange> last_exchange,
                                             span<std::uint16_t> visits) const {
        nart_rendezvous rv{};
        nart_status s = nart_planner_rendezvous_all_meet(
            p_, s0, states.data(), states.size(), last_exchange.data(), last_exchange.size(),
            visits.data(), visits.size(), &rv);
        return value_or_fail(s, "nart_planner_rendezvous_all_meet", rv);
    }
    /** `nart_replan` from the rendezvous `at`, without a callback. */
    ret<nart_replan_result> replan(replan_scratch &scratch, const nart_rendezvous &at,
                                   const nart_plan_config &cfg) {
        nart_replan_result r{};
        nart_status s = nart_replan(p_, scratch.get(), &at, &cfg, nullptr, nullptr, &r);
        return value_or_fail(s, "nart_replan", r);
    }
    /** `nart_replan` with a progress callable, as `plan(cfg, progress)`. */
    template <class F>
    ret<nart_replan_result> replan(replan_scratch &scratch, const nart_rendezvous &at,
                                   const nart_plan_config &cfg, F &&progress) {
        using Fn = std::remove_reference_t<F>;
        detail::progress_context<Fn> ctx(&progress);
        nart_replan_result r{};
        nart_status s = nart_replan(p_, scratch.get(), &at, &cfg,
                                    &detail::progress_trampoline<Fn>, &ctx, &r);
        detail::rethrow_caught(ctx);
        return value_or_fail(s, "nart_replan", r);
    }

  private:
    planner(nart_planner *p, bool heap) noexcept : p_(p), heap_(heap) {}

    ret<void> check(nart_status s, const char *function) const {
        return detail::check(p_, s, function);
    }
    template <class T>
    ret<T> value_or_fail(nart_status s, const char *function, T v) const {
        return detail::value_or_fail(p_, s, function, std::move(v));
    }
    template <class T>
    ret<T> fail(nart_status s, const char *function) const {
        return detail::fail<T>(detail::capture(p_, s, function));
    }
    template <class Path, class Reader>
    ret<Path> read_path(std::size_t uav, Reader reader, const char *function) const {
        Path path;
        std::size_t len = 0;
        nart_status s = reader(p_, uav, nullptr, 0, &len);
        if (s != NART_BUFFER_TOO_SMALL && s != NART_OK) return fail<Path>(s, function);
        if (len > Path::capacity) {
            return detail::fail<Path>(
                error_info(NART_CAPACITY_EXCEEDED, function, "path longer than NART_MAX_STEPS"));
        }
        s = reader(p_, uav, path.data(), len, &len);
        if (s != NART_OK) return fail<Path>(s, function);
        path.resize(len);
        return path;
    }

    nart_planner *p_ = nullptr;
    bool heap_ = false;
};

/**
 * Static storage that always fits a flight: `NART_FLIGHT_SIZE_MAX` bytes
 * aligned to `NART_FLIGHT_ALIGN_MAX`. It must outlive the flight.
 */
struct flight_storage {
    /** The memory. */
    alignas(NART_FLIGHT_ALIGN_MAX) unsigned char memory[NART_FLIGHT_SIZE_MAX];
    /** The memory as a span. */
    span<unsigned char> bytes() noexcept { return span<unsigned char>(memory, sizeof memory); }
};

/**
 * One UAV's flight agent (`nart_flight_*`) in caller storage, ended by the
 * destructor (`nart_flight_deinit`). Movable, not copyable. `init` and
 * `meet` report the planner's last error; the other calls the flight's.
 */
class flight {
  public:
    /** No flight (what a moved-from object holds). */
    flight() noexcept = default;
    /**
     * Starts UAV `uav`'s agent in `mem` (at least `nart_flight_size()` bytes
     * aligned to `nart_flight_align()`, checked here first) from `p`'s
     * mission and current plan. `mem` must outlive it.
     */
    static ret<flight> init(span<unsigned char> mem, planner &p, std::size_t uav) {
        error_info e = detail::check_memory(mem, nart_flight_size(), nart_flight_align(),
                                            "nart_flight_init", "nart_flight");
        if (e.status() != NART_OK) return detail::fail<flight>(e);
        nart_flight *f = nullptr;
        nart_status s = nart_flight_init(mem.data(), mem.size(), p.get(), uav, &f);
        if (s != NART_OK) return detail::fail<flight>(detail::capture(p.get(), s, "nart_flight_init"));
        return flight(f);
    }
    /** Ends the flight (`reset()`). */
    ~flight() { reset(); }
    flight(const flight &) = delete;
    flight &operator=(const flight &) = delete;
    /** Takes `other`'s flight; `other` is left empty. */
    flight(flight &&other) noexcept : f_(std::exchange(other.f_, nullptr)) {}
    /** Ends this flight, then takes `other`'s. */
    flight &operator=(flight &&other) noexcept {
        if (this != &other) {
            reset();
            f_ = std::exchange(other.f_, nullptr);
        }
        return *this;
    }
    /** Ends the flight now (its memory is the caller's again). */
    void reset() noexcept {
        if (f_ != nullptr) nart_flight_deinit(f_);
        f_ = nullptr;
    }
    /** The C handle (NULL if empty). */
    nart_flight *get() const noexcept { return f_; }
    /** Whether it holds a flight. */
    explicit operator bool() const noexcept { return f_ != nullptr; }

    /** `nart_flight_observe`: after flying `step`. */
    ret<void> observe(std::uint16_t step) {
        return check(nart_flight_observe(f_, step), "nart_flight_observe");
    }
    /** `nart_flight_knowledge_message` into `buf`: the bytes written. */
    ret<std::size_t> knowledge_message(span<std::uint8_t> buf) const {
        std::size_t n = 0;
        nart_status s = nart_flight_knowledge_message(f_, buf.data(), buf.size(), &n);
        return value_or_fail(s, "nart_flight_knowledge_message", n);
    }
    /**
     * `nart_flight_delta_message` for the peers' knowledge messages
     * (`peers[i]`, `peer_lens[i]` bytes) into `buf`: the bytes written.
     */
    ret<std::size_t> delta_message(span<const std::uint8_t *const> peers,
                                   span<const std::size_t> peer_lens, span<std::uint8_t> buf) {
        if (peers.size() != peer_lens.size()) {
            return detail::fail<std::size_t>(error_info(NART_INVALID_ARGUMENT,
                                                        "nart_flight_delta_message",
                                                        "peers and peer_lens differ in length"));
        }
        std::size_t n = 0;
        nart_status s = nart_flight_delta_message(f_, peers.data(), peer_lens.data(), peers.size(),
                                                  buf.data(), buf.size(), &n);
        return value_or_fail(s, "nart_flight_delta_message", n);
    }
    /**
     * `nart_flight_meet` with planner `p` (the flight's mission), the
     * messages `msgs[i]` of `lens[i]` bytes, replanning with `replan` if
     * not NULL.
     */
    ret<nart_flight_meeting> meet(planner &p, std::uint16_t step, std::uint32_t members,
                                  span<const std::uint8_t *const> msgs,
                                  span<const std::size_t> lens, const nart_plan_config *replan) {
        if (msgs.size() != lens.size()) {
            return detail::fail<nart_flight_meeting>(error_info(
                NART_INVALID_ARGUMENT, "nart_flight_meet", "msgs and lens differ in length"));
        }
        nart_flight_meeting m{};
        nart_status s = nart_flight_meet(f_, p.get(), step, members, msgs.data(), lens.data(),
                                         msgs.size(), replan, &m);
        return detail::value_or_fail(p.get(), s, "nart_flight_meet", m);
    }
    /** `nart_flight_digest`. */
    ret<std::uint64_t> digest() const {
        std::uint64_t d = 0;
        nart_status s = nart_flight_digest(f_, &d);
        return value_or_fail(s, "nart_flight_digest", d);
    }
    /** `nart_flight_revision` of UAV `uav`. */
    ret<std::uint32_t> revision(std::size_t uav) const {
        std::uint32_t r = 0;
        nart_status s = nart_flight_revision(f_, uav, &r);
        return value_or_fail(s, "nart_flight_revision", r);
    }
    /** `nart_flight_path_cells` of UAV `uav`. */
    ret<cell_path> path_cells(std::size_t uav) const {
        cell_path path;
        std::size_t len = 0;
        nart_status s = nart_flight_path_cells(f_, uav, path.data(), cell_path::capacity, &len);
        if (s != NART_OK) return value_or_fail(s, "nart_flight_path_cells", path);
        path.resize(len);
        return path;
    }

  private:
    explicit flight(nart_flight *f) noexcept : f_(f) {}
    /** The error of a failed flight call, with the flight's last error. */
    error_info capture(nart_status s, const char *function) const noexcept {
        error_info e(s, function, nullptr);
        nart_status r = nart_flight_last_error(f_, e.message_buffer(), NART_ERROR_CAPACITY);
        if (r != NART_OK && r != NART_BUFFER_TOO_SMALL) e.set_message(nullptr);
        return e;
    }
    ret<void> check(nart_status s, const char *function) const {
        if (!is_ok(s)) return detail::fail<void>(capture(s, function));
        return ret<void>();
    }
    template <class T>
    ret<T> value_or_fail(nart_status s, const char *function, T v) const {
        if (!is_ok(s)) return detail::fail<T>(capture(s, function));
        return v;
    }

    nart_flight *f_ = nullptr;
};

}  // namespace nart

#endif /* NARTPLAN_HPP */
