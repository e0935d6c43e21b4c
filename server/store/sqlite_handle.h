#pragma once
// RAII for sqlite3 connections and prepared statements, and a checked exec.
#include <sqlite3.h>

#include <stdexcept>
#include <string>

#include "server/store/job_store.h"

namespace mist::server {

/// A disk that is full, read-only or failing, or a lock held too long, is StoreUnavailable
/// (the request may succeed later); anything else is a plain error.
[[noreturn]] inline void throw_sqlite_error(int rc, const std::string& what) {
    switch (rc & 0xff) {  // the primary result code
        case SQLITE_FULL:
            throw StoreUnavailable(what, true);
        case SQLITE_READONLY:
        case SQLITE_IOERR:
        case SQLITE_CANTOPEN:
        case SQLITE_BUSY:
            throw StoreUnavailable(what, false);
        default:
            throw std::runtime_error(what);
    }
}

class SqliteStatement {
  public:
    SqliteStatement(sqlite3* db, const char* sql) : m_db(db) {
        if (sqlite3_prepare_v2(db, sql, -1, &m_stmt, nullptr) != SQLITE_OK)
            throw std::runtime_error(std::string("sqlite prepare: ") + sqlite3_errmsg(db));
    }
    ~SqliteStatement() { sqlite3_finalize(m_stmt); }
    SqliteStatement(const SqliteStatement&) = delete;
    SqliteStatement& operator=(const SqliteStatement&) = delete;

    SqliteStatement& bind(int i, int64_t v) { return check(sqlite3_bind_int64(m_stmt, i, v)); }
    SqliteStatement& bind(int i, double v) { return check(sqlite3_bind_double(m_stmt, i, v)); }
    SqliteStatement& bind(int i, const std::string& v) {
        return check(sqlite3_bind_text(m_stmt, i, v.data(), int(v.size()), SQLITE_TRANSIENT));
    }
    SqliteStatement& bind_null(int i) { return check(sqlite3_bind_null(m_stmt, i)); }
    SqliteStatement& bind_blob(int i, const std::string& v) {
        return check(sqlite3_bind_blob(m_stmt, i, v.data(), int(v.size()), SQLITE_TRANSIENT));
    }
    /// For running the statement again with new bindings.
    void reset() {
        sqlite3_reset(m_stmt);
        sqlite3_clear_bindings(m_stmt);
    }

    /// Steps once: true while rows come, false when done; throws on error.
    bool step() {
        const int rc = sqlite3_step(m_stmt);
        if (rc == SQLITE_ROW) return true;
        if (rc == SQLITE_DONE) return false;
        throw_sqlite_error(rc, std::string("sqlite step: ") + sqlite3_errmsg(m_db));
    }
    int64_t column_int(int i) { return sqlite3_column_int64(m_stmt, i); }
    double column_double(int i) { return sqlite3_column_double(m_stmt, i); }
    /// Text or blob bytes (a blob is read without conversion).
    std::string column_text(int i) {
        if (sqlite3_column_type(m_stmt, i) == SQLITE_BLOB) {
            const auto* b = static_cast<const char*>(sqlite3_column_blob(m_stmt, i));
            return b ? std::string(b, size_t(sqlite3_column_bytes(m_stmt, i))) : std::string();
        }
        const auto* t = sqlite3_column_text(m_stmt, i);
        return t ? std::string(reinterpret_cast<const char*>(t),
                               size_t(sqlite3_column_bytes(m_stmt, i)))
                 : std::string();
    }

  private:
    SqliteStatement& check(int rc) {
        if (rc != SQLITE_OK)
            throw std::runtime_error(std::string("sqlite bind: ") + sqlite3_errmsg(m_db));
        return *this;
    }
    sqlite3* m_db;
    sqlite3_stmt* m_stmt = nullptr;
};

inline void sqlite_exec(sqlite3* db, const char* sql) {
    char* err = nullptr;
    if (const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err); rc != SQLITE_OK) {
        std::string msg = err ? err : "unknown error";
        sqlite3_free(err);
        throw_sqlite_error(rc, "sqlite: " + msg);
    }
}

}  // namespace mist::server
