# can-defs
