// The tesserad executable: --check-config, a bad flag, and a start/stop through SIGTERM.

#include "daemon_test_client.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <signal.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace tessera::server::test {
namespace {

/// Runs tesserad with `args`, returns its exit status and stdout.
std::pair<int, std::string> runTesserad(const std::string& args) {
    const std::string command = std::string(TESSERAD_PATH) + " " + args + " 2>/dev/null";
    FILE* pipe = ::popen(command.c_str(), "r");
    std::string out;
    std::array<char, 4096> buffer{};
    while (pipe != nullptr && std::fgets(buffer.data(), int(buffer.size()), pipe) != nullptr) {
        out += buffer.data();
    }
    const int status = pipe != nullptr ? ::pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(TesseradProcess, CheckConfigPrintsTheConfigurationAndExitsZero) {
    auto [status, out] = runTesserad("--check-config --workers 3");
    EXPECT_EQ(status, 0);
    EXPECT_NE(out.find("listen"), std::string::npos) << out;
    EXPECT_NE(out.find("workers = 3"), std::string::npos) << out;
}

TEST(TesseradProcess, UnknownFlagIsAUsageError) {
    EXPECT_EQ(runTesserad("--no-such-flag").first, 2);
}

TEST(TesseradProcess, StartsServesAndExitsZeroOnSigterm) {
    char pattern[] = "/tmp/tesserad-proc-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    const std::string socketPath = std::string(pattern) + "/t.sock";
    const std::string listen = "unix:" + socketPath;
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        ::execl(TESSERAD_PATH, "tesserad", "--listen", listen.c_str(), "--http", "", "--workers",
                "1", "--log-level", "warn", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    std::unique_ptr<TestClient> client;
    for (int i = 0; i < 500 && !client; ++i) {
        client = TestClient::connectUnix(socketPath);
        if (!client) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_NE(client, nullptr) << "tesserad did not listen on " << socketPath;
    EXPECT_TRUE(client->hello().has_value());
    ASSERT_EQ(::kill(child, SIGTERM), 0);
    EXPECT_TRUE(client->receiveType(wire::MessageType::kDrain).has_value());
    EXPECT_TRUE(client->waitForClose());
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_FALSE(std::filesystem::exists(socketPath));
    std::filesystem::remove_all(pattern);
}

} // namespace
} // namespace tessera::server::test
