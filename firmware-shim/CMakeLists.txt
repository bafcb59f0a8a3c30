# firmware-shim
