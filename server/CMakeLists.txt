# tesserad, the daemon, lands with issue #3 (wire protocol, scheduling, ops port).
