// A TCP client on 127.0.0.1 for tests that play a peer of the daemon's TCP ports.
#pragma once

namespace lauv::test {

// A connected socket to 127.0.0.1:port, or -1.
int connect_loopback_tcp(int port);

}  // namespace lauv::test
