#include "mrt/util/AtomicFile.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mrt {
namespace {

/// "cannot <what> <path> (<step>): <strerror(errno)>", read before errno can change.
Error systemError(const char* what, const std::string& path, const char* step) {
    std::string message = std::string("cannot ") + what + " " + path;
    if (step[0] != '\0')
        message += std::string(" (") + step + ")";
    return Error{message + ": " + std::strerror(errno)};
}

/// Write all of `data` to `fd`, retrying short writes and interrupted calls.
bool writeAll(int fd, std::string_view data) {
    while (!data.empty()) {
        ssize_t n = ::write(fd, data.data(), data.size());
        if (n < 0) {
            if (errno == EINTR)
                continue;
            return false;
        }
        data.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
}

/// Flush a directory entry change (the rename) to disk.
bool syncDirectory(const std::string& dir) {
    int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return false;
    // Some file systems cannot fsync a directory (EINVAL); the rename itself is still atomic.
    bool ok = ::fsync(fd) == 0 || errno == EINVAL;
    int savedErrno = errno;
    ::close(fd);
    errno = savedErrno;
    return ok;
}

} // namespace

Status writeFileAtomically(const std::string& path, std::string_view contents) {
    const std::string tmpPath = path + ".tmp-" + std::to_string(::getpid());

    // Keep the permissions of the file being replaced; a new file gets 0644 less the umask.
    mode_t mode = 0644;
    struct stat existing {};
    if (::stat(path.c_str(), &existing) == 0)
        mode = existing.st_mode & 07777;

    int fd = ::open(tmpPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
    if (fd < 0)
        return systemError("write", path, "create temporary file");

    // On failure: capture errno for the message, then remove the temporary file.
    auto fail = [&](const char* step) {
        Error error = systemError("write", path, step);
        if (fd >= 0)
            ::close(fd);
        ::unlink(tmpPath.c_str());
        return error;
    };

    if (!writeAll(fd, contents))
        return fail("write");
    // The data must be on disk before the rename makes it visible under `path`.
    if (::fsync(fd) != 0)
        return fail("fsync");
    int closeResult = ::close(fd);
    fd = -1;
    if (closeResult != 0)
        return fail("close");
    if (::rename(tmpPath.c_str(), path.c_str()) != 0)
        return fail("rename");

    std::string dir = std::filesystem::path(path).parent_path().string();
    if (!syncDirectory(dir.empty() ? "." : dir))
        return systemError("write", path, "fsync folder");
    return {};
}

Result<std::string> readFile(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return systemError("open", path, "");

    std::string contents;
    char buffer[1 << 16];
    for (;;) {
        ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            Error error = systemError("read", path, "");
            ::close(fd);
            return error;
        }
        if (n == 0)
            break;
        contents.append(buffer, static_cast<std::size_t>(n));
    }
    ::close(fd);
    return contents;
}

} // namespace mrt
