// A FIFO fed by a thread, for readers that must not need to seek (the OBJ loader reads its file twice): the
// thread waits up to 20 s for a reader to open the FIFO, writes the content and closes it, so a reader that
// never comes cannot hang the test. POSIX (mkfifo).
#pragma once

#include <cerrno>
#include <chrono>
#include <string>
#include <thread>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace test {

class FifoFeeder {
public:
    FifoFeeder(const std::string& path, std::string content) : made_(::mkfifo(path.c_str(), 0600) == 0) {
        if (!made_) return;
        thread_ = std::thread([path, content = std::move(content)] {
            const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
            int fd = -1;
            // A non-blocking open for writing fails (ENXIO) until a reader has the FIFO open.
            while ((fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK)) < 0 && errno == ENXIO && std::chrono::steady_clock::now() < deadline)
                std::this_thread::sleep_for(std::chrono::milliseconds(5));
            if (fd < 0) return;
            ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
            for (std::size_t done = 0; done < content.size();) {
                const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
                if (n <= 0) break;
                done += std::size_t(n);
            }
            ::close(fd);
        });
    }
    FifoFeeder(const FifoFeeder&) = delete;
    FifoFeeder& operator=(const FifoFeeder&) = delete;
    ~FifoFeeder() { if (thread_.joinable()) thread_.join(); }
    bool made() const { return made_; }

private:
    bool made_;
    std::thread thread_;
};

}  // namespace test
