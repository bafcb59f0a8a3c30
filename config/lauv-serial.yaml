# The real LAUV's serial devices on pseudo-terminals, for its unmodified on-board software
# (DUNE) on the same machine: the vehicle of lauv.yaml, the six serial twins instead of the
# CAN twins. Point the on-board configuration at the symlinks (config/dune-lauv-hil.ini).
#   lauv-hil run --config config/lauv-serial.yaml
extends: lauv.yaml

devices_on: serial

serial:
  # tty_dir: the default, this user's private $XDG_RUNTIME_DIR/lauv-hil/tty or /tmp/lauv-hil-<uid>/tty
  # (`lauv-hil run` prints each pty's path; `lauv-onboard-serial` looks there too).
  devices:
    broom:  { link: pty, path: broom,  baud: 115200 }
    scrtv4: { link: pty, path: scrtv4, baud: 115200 }
    keller: { link: pty, path: keller, baud: 9600, local_echo: true }   # DUNE: Serial Port - Local Echo = 1
    ahrs:   { link: pty, path: ahrs,   baud: 115200 }
    umodem: { link: pty, path: umodem, baud: 19200 }
    gps:    { link: pty, path: gps,    baud: 57600 }
