-- Wireshark dissector for the edgegrasp wire protocol, version 1 (protocol/SPEC.md).
--
--   tshark -X lua_script:tools/wireshark/edgegrasp.lua -r capture.pcapng -Y edgegrasp
--   or copy this file to ~/.local/lib/wireshark/plugins/ (tools/wireshark/README.md).
--
-- What it shows: the 24-byte header (both CRC-32Cs verified), every message of SPEC.md §5 with its
-- fields, error codes by name, the field rules of §4/§5 as expert info, a frame's answer (GRASPS
-- -> FRAME, PONG -> PING) and the per-direction seq rule of §7. Frames split across TCP segments
-- are reassembled, several frames in one segment are each dissected. The stream has no
-- resynchronisation (SPEC.md §2): after a bad magic, framing version or length the rest of the
-- segment is shown undecoded, as a receiver closes there; a frame with a bad header CRC is taken
-- as far as the segment holds it (its length is not trusted for reassembly).
--
-- Registered on TCP port 7443 (the server's default; preference "ports"), on the same ports of
-- the TLS dissector (decrypted application data), as a heuristic on TCP and TLS (the magic, the
-- framing version and a valid header CRC), and for "Decode As" (tshark -d tcp.port==N,edgegrasp).
-- A TLS stream on a registered port is handed to the TLS dissector, so plaintext (--insecure) and
-- TLS captures on the same port both decode.
--
-- Written for and tested on Wireshark 4.0 (Lua 5.2, bit32); without bit32 (Lua 5.3/5.4 builds)
-- it uses the native bit operators (untested).

local DESCRIPTION = "edgegrasp wire protocol"
local egrp = Proto("edgegrasp", DESCRIPTION)

---------------------------------------------------------------------------------------------------
-- Constants of SPEC.md
---------------------------------------------------------------------------------------------------
local HEADER_SIZE = 24
local MAGIC = "EGRP"
local FRAMING_VERSION = 1
local PAYLOAD_CEILING = 16 * 1024 * 1024 -- §4: absolute ceiling of a payload
local MAX_DEVICE_ID = 64
local MAX_REASON = 256
local MAX_ERROR_TEXT = 1024
local MAX_GRASPS = 1024
local MAX_DIM = 8192
local GRASP_SIZE = 44
-- f32(pi/2): a grasp angle must lie in [-pi/2, pi/2) as the receiver compares it in binary32.
local HALF_PI_F32 = 1.5707963705062866

local TYPE = {
    HELLO = 1, HELLO_ACK = 2, FRAME = 3, GRASPS = 4, PING = 5, PONG = 6, ERROR = 7, BYE = 8,
}
local TYPE_NAMES = {
    [1] = "HELLO", [2] = "HELLO_ACK", [3] = "FRAME", [4] = "GRASPS",
    [5] = "PING", [6] = "PONG", [7] = "ERROR", [8] = "BYE",
}
local SCHEME_NAMES = { [1] = "LATENT", [2] = "JPEG", [3] = "RAW" }
local SCHEME = { LATENT = 1, JPEG = 2, RAW = 3 }
local ERROR_NAMES = {
    [0] = "ok", [1] = "bad_magic", [2] = "unsupported_version", [3] = "bad_header_crc",
    [4] = "bad_payload_crc", [5] = "too_large", [6] = "bad_type", [7] = "bad_flags",
    [8] = "bad_field", [9] = "unexpected_message", [10] = "unknown_model", [11] = "unauthorized",
    [12] = "unsupported_scheme", [13] = "overloaded", [14] = "timeout", [15] = "shutting_down",
    [16] = "internal",
}
-- Wireshark's checksum status values (as proto_tree_add_checksum uses them).
local CRC_STATUS_NAMES = { [0] = "Bad", [1] = "Good", [2] = "Unverified" }
local CRC_BAD, CRC_GOOD, CRC_UNVERIFIED = 0, 1, 2

-- Fixed payload sizes, and the fixed part of the variable-size messages.
local FIXED_SIZE = { [TYPE.PING] = 8, [TYPE.PONG] = 16, [TYPE.BYE] = 2 }
local MIN_SIZE = {
    [TYPE.HELLO] = 21, [TYPE.HELLO_ACK] = 14, [TYPE.FRAME] = 32, [TYPE.GRASPS] = 20,
    [TYPE.PING] = 8, [TYPE.PONG] = 16, [TYPE.ERROR] = 4, [TYPE.BYE] = 2,
}

---------------------------------------------------------------------------------------------------
-- CRC-32C (Castagnoli): reflected polynomial 0x82F63B78, init and final xor 0xFFFFFFFF
---------------------------------------------------------------------------------------------------
local band, bxor, rshift
if bit32 then
    band, bxor, rshift = bit32.band, bit32.bxor, bit32.rshift
else
    -- Lua 5.3+ without bit32: native operators, compiled at run time so Lua 5.2 still parses us.
    local ops = load("return function(a, b) return a & b end, function(a, b) return a ~ b end, "
        .. "function(a, n) return (a & 0xFFFFFFFF) >> n end")
    band, bxor, rshift = ops()
end

local CRC_TABLE = {}
for i = 0, 255 do
    local c = i
    for _ = 1, 8 do
        if band(c, 1) ~= 0 then
            c = bxor(rshift(c, 1), 0x82F63B78)
        else
            c = rshift(c, 1)
        end
    end
    CRC_TABLE[i] = c
end

-- CRC-32C of `len` bytes of `tvb` from `offset` (0 for no bytes).
local function crc32c(tvb, offset, len)
    local crc = 0xFFFFFFFF
    if len > 0 then
        local raw = tvb:raw(offset, len)
        local chunk = 4096 -- string.byte returns its bytes on the Lua stack
        for i = 1, len, chunk do
            local bytes = { raw:byte(i, math.min(i + chunk - 1, len)) }
            for k = 1, #bytes do
                crc = bxor(CRC_TABLE[band(bxor(crc, bytes[k]), 0xFF)], rshift(crc, 8))
            end
        end
    end
    crc = bxor(crc, 0xFFFFFFFF)
    if crc < 0 then crc = crc + 4294967296 end
    return crc
end

---------------------------------------------------------------------------------------------------
-- Fields
---------------------------------------------------------------------------------------------------
local US = base.DEC + base.UNIT_STRING
local F = {
    -- header
    magic = ProtoField.bytes("edgegrasp.magic", "Magic"),
    version = ProtoField.uint8("edgegrasp.version", "Framing version", base.DEC),
    type = ProtoField.uint8("edgegrasp.type", "Type", base.DEC, TYPE_NAMES),
    flags = ProtoField.uint16("edgegrasp.flags", "Flags", base.HEX),
    seq = ProtoField.uint32("edgegrasp.seq", "Seq", base.DEC),
    payload_length = ProtoField.uint32("edgegrasp.payload_length", "Payload length", base.DEC),
    payload_crc = ProtoField.uint32("edgegrasp.payload_crc", "Payload CRC-32C", base.HEX),
    payload_crc_status = ProtoField.uint8("edgegrasp.payload_crc.status", "Payload CRC status",
        base.DEC, CRC_STATUS_NAMES),
    payload_crc_computed = ProtoField.uint32("edgegrasp.payload_crc.computed",
        "Computed payload CRC-32C", base.HEX),
    header_crc = ProtoField.uint32("edgegrasp.header_crc", "Header CRC-32C", base.HEX),
    header_crc_status = ProtoField.uint8("edgegrasp.header_crc.status", "Header CRC status",
        base.DEC, CRC_STATUS_NAMES),
    header_crc_computed = ProtoField.uint32("edgegrasp.header_crc.computed",
        "Computed header CRC-32C", base.HEX),
    payload = ProtoField.bytes("edgegrasp.payload", "Payload"),
    trailing = ProtoField.bytes("edgegrasp.trailing", "Trailing bytes"),
    undecoded = ProtoField.bytes("edgegrasp.undecoded", "Undecoded stream bytes"),
    request_in = ProtoField.framenum("edgegrasp.request_in", "Request in", base.NONE,
        frametype.REQUEST),
    response_in = ProtoField.framenum("edgegrasp.response_in", "Response in", base.NONE,
        frametype.RESPONSE),
    time = ProtoField.relative_time("edgegrasp.time", "Time since request"),

    -- HELLO
    hello_version_min = ProtoField.uint16("edgegrasp.hello.version_min", "Version min", base.DEC),
    hello_version_max = ProtoField.uint16("edgegrasp.hello.version_max", "Version max", base.DEC),
    hello_device_id_length = ProtoField.uint8("edgegrasp.hello.device_id_length",
        "Device id length", base.DEC),
    hello_device_id = ProtoField.string("edgegrasp.hello.device_id", "Device id", base.UNICODE),
    hello_model_id = ProtoField.uint64("edgegrasp.hello.model_id", "Model id", base.HEX),
    hello_schemes = ProtoField.uint32("edgegrasp.hello.schemes", "Schemes", base.HEX),
    hello_schemes_latent = ProtoField.bool("edgegrasp.hello.schemes.latent", "LATENT", 32,
        { "offered", "not offered" }, 0x00000002),
    hello_schemes_jpeg = ProtoField.bool("edgegrasp.hello.schemes.jpeg", "JPEG", 32,
        { "offered", "not offered" }, 0x00000004),
    hello_schemes_raw = ProtoField.bool("edgegrasp.hello.schemes.raw", "RAW", 32,
        { "offered", "not offered" }, 0x00000008),
    hello_schemes_other = ProtoField.uint32("edgegrasp.hello.schemes.other", "Other bits",
        base.HEX, nil, 0xFFFFFFF1),
    hello_latent_channels = ProtoField.uint16("edgegrasp.hello.latent_channels",
        "Latent channels", base.DEC),
    hello_downsample = ProtoField.uint16("edgegrasp.hello.downsample", "Downsample", base.DEC),

    -- HELLO_ACK
    hello_ack_status = ProtoField.uint16("edgegrasp.hello_ack.status", "Status", base.DEC,
        ERROR_NAMES),
    hello_ack_version = ProtoField.uint16("edgegrasp.hello_ack.version", "Version", base.DEC),
    hello_ack_max_payload = ProtoField.uint32("edgegrasp.hello_ack.max_payload", "Max payload",
        US, { " bytes" }),
    hello_ack_idle_timeout_ms = ProtoField.uint32("edgegrasp.hello_ack.idle_timeout_ms",
        "Idle timeout", US, { " ms" }),
    hello_ack_reason_length = ProtoField.uint16("edgegrasp.hello_ack.reason_length",
        "Reason length", base.DEC),
    hello_ack_reason = ProtoField.string("edgegrasp.hello_ack.reason", "Reason", base.UNICODE),

    -- FRAME
    frame_capture_us = ProtoField.uint64("edgegrasp.frame.capture_us", "Capture time (us)",
        base.DEC),
    frame_scheme = ProtoField.uint8("edgegrasp.frame.scheme", "Scheme", base.DEC, SCHEME_NAMES),
    frame_reserved = ProtoField.uint8("edgegrasp.frame.reserved", "Reserved", base.HEX),
    frame_channels = ProtoField.uint16("edgegrasp.frame.channels", "Channels", base.DEC),
    frame_height = ProtoField.uint16("edgegrasp.frame.height", "Height", base.DEC),
    frame_width = ProtoField.uint16("edgegrasp.frame.width", "Width", base.DEC),
    frame_image_height = ProtoField.uint16("edgegrasp.frame.image_height", "Image height",
        base.DEC),
    frame_image_width = ProtoField.uint16("edgegrasp.frame.image_width", "Image width", base.DEC),
    frame_scale = ProtoField.float("edgegrasp.frame.scale", "Scale"),
    frame_zero_point = ProtoField.int32("edgegrasp.frame.zero_point", "Zero point", base.DEC),
    frame_data_length = ProtoField.uint32("edgegrasp.frame.data_length", "Data length", US,
        { " bytes" }),
    frame_data = ProtoField.bytes("edgegrasp.frame.data", "Data"),
    frame_shape = ProtoField.string("edgegrasp.frame.shape", "Shape (channels x height x width)"),
    frame_image_size = ProtoField.string("edgegrasp.frame.image_size",
        "Image size (height x width)"),

    -- GRASPS
    grasps_frame_seq = ProtoField.uint32("edgegrasp.grasps.frame_seq", "Frame seq", base.DEC),
    grasps_queue_us = ProtoField.uint32("edgegrasp.grasps.queue_us", "Queue time", US, { " us" }),
    grasps_decode_us = ProtoField.uint32("edgegrasp.grasps.decode_us", "Decode time", US,
        { " us" }),
    grasps_detect_us = ProtoField.uint32("edgegrasp.grasps.detect_us", "Detect time", US,
        { " us" }),
    grasps_count = ProtoField.uint16("edgegrasp.grasps.count", "Count", base.DEC),
    grasps_reserved = ProtoField.uint16("edgegrasp.grasps.reserved", "Reserved", base.HEX),
    grasp = ProtoField.none("edgegrasp.grasp", "Grasp"),
    grasp_index = ProtoField.uint16("edgegrasp.grasp.index", "Index", base.DEC),
    grasp_cx = ProtoField.float("edgegrasp.grasp.cx", "Centre x (px)"),
    grasp_cy = ProtoField.float("edgegrasp.grasp.cy", "Centre y (px)"),
    grasp_width = ProtoField.float("edgegrasp.grasp.width", "Width (opening, px)"),
    grasp_height = ProtoField.float("edgegrasp.grasp.height", "Height (plate, px)"),
    grasp_angle = ProtoField.float("edgegrasp.grasp.angle", "Angle (rad)"),
    grasp_score = ProtoField.float("edgegrasp.grasp.score", "Score"),
    grasp_box_x0 = ProtoField.float("edgegrasp.grasp.box_x0", "Object box x0 (px)"),
    grasp_box_y0 = ProtoField.float("edgegrasp.grasp.box_y0", "Object box y0 (px)"),
    grasp_box_x1 = ProtoField.float("edgegrasp.grasp.box_x1", "Object box x1 (px)"),
    grasp_box_y1 = ProtoField.float("edgegrasp.grasp.box_y1", "Object box y1 (px)"),
    grasp_object_id = ProtoField.uint16("edgegrasp.grasp.object_id", "Object id", base.DEC),
    grasp_reserved = ProtoField.uint16("edgegrasp.grasp.reserved", "Reserved", base.HEX),

    -- PING / PONG
    ping_sent_us = ProtoField.uint64("edgegrasp.ping.sent_us", "Sent (us, sender's clock)",
        base.DEC),
    pong_echo_us = ProtoField.uint64("edgegrasp.pong.echo_us", "Echo (us, the PING's sent_us)",
        base.DEC),
    pong_server_us = ProtoField.uint64("edgegrasp.pong.server_us",
        "Responder time (us, its clock)", base.DEC),

    -- ERROR / BYE
    error_code = ProtoField.uint16("edgegrasp.error.code", "Code", base.DEC, ERROR_NAMES),
    error_text_length = ProtoField.uint16("edgegrasp.error.text_length", "Text length", base.DEC),
    error_text = ProtoField.string("edgegrasp.error.text", "Text", base.UNICODE),
    bye_reason = ProtoField.uint16("edgegrasp.bye.reason", "Reason", base.DEC, ERROR_NAMES),
}
local field_names = {}
for name in pairs(F) do field_names[#field_names + 1] = name end
table.sort(field_names)
local field_list = {}
for i, name in ipairs(field_names) do field_list[i] = F[name] end
egrp.fields = field_list

---------------------------------------------------------------------------------------------------
-- Expert info
---------------------------------------------------------------------------------------------------
local E = {
    bad_magic = ProtoExpert.new("edgegrasp.expert.bad_magic",
        "Bad magic (not EGRP): bad_magic", expert.group.MALFORMED, expert.severity.ERROR),
    bad_version = ProtoExpert.new("edgegrasp.expert.bad_version",
        "Framing version is not 1: unsupported_version", expert.group.MALFORMED,
        expert.severity.ERROR),
    bad_header_crc = ProtoExpert.new("edgegrasp.expert.bad_header_crc",
        "Header CRC-32C mismatch: bad_header_crc", expert.group.CHECKSUM, expert.severity.ERROR),
    bad_payload_crc = ProtoExpert.new("edgegrasp.expert.bad_payload_crc",
        "Payload CRC-32C mismatch: bad_payload_crc", expert.group.CHECKSUM, expert.severity.ERROR),
    bad_type = ProtoExpert.new("edgegrasp.expert.bad_type", "Type not in 1..8: bad_type",
        expert.group.MALFORMED, expert.severity.ERROR),
    bad_flags = ProtoExpert.new("edgegrasp.expert.bad_flags", "Reserved flag bits set: bad_flags",
        expert.group.PROTOCOL, expert.severity.ERROR),
    too_large = ProtoExpert.new("edgegrasp.expert.too_large",
        "Payload length above the 16 MiB ceiling: too_large", expert.group.MALFORMED,
        expert.severity.ERROR),
    above_limit = ProtoExpert.new("edgegrasp.expert.above_limit",
        "Payload length above the receiver's announced max_payload: too_large",
        expert.group.PROTOCOL, expert.severity.WARN),
    bad_length = ProtoExpert.new("edgegrasp.expert.bad_length",
        "Payload of the wrong size for its type: bad_field", expert.group.MALFORMED,
        expert.severity.ERROR),
    bad_field = ProtoExpert.new("edgegrasp.expert.bad_field",
        "A field breaks a rule of SPEC.md: bad_field", expert.group.PROTOCOL,
        expert.severity.ERROR),
    seq_order = ProtoExpert.new("edgegrasp.expert.seq_order",
        "Seq not greater than the previous frame's in this direction: unexpected_message",
        expert.group.SEQUENCE, expert.severity.WARN),
    unexpected = ProtoExpert.new("edgegrasp.expert.unexpected",
        "Message not allowed here (SPEC.md §7): unexpected_message", expert.group.SEQUENCE,
        expert.severity.WARN),
    incomplete = ProtoExpert.new("edgegrasp.expert.incomplete",
        "Frame incomplete (TCP reassembly off, or the capture ends)", expert.group.REASSEMBLE,
        expert.severity.WARN),
}
egrp.experts = {
    E.bad_magic, E.bad_version, E.bad_header_crc, E.bad_payload_crc, E.bad_type, E.bad_flags,
    E.too_large, E.above_limit, E.bad_length, E.bad_field, E.seq_order, E.unexpected,
    E.incomplete,
}

---------------------------------------------------------------------------------------------------
-- Preferences
---------------------------------------------------------------------------------------------------
local DEFAULT_PORTS = "7443"
egrp.prefs.ports = Pref.range("TCP ports", DEFAULT_PORTS,
    "TCP ports of edgegrasp servers (also registered for TLS application data)", 65535)
egrp.prefs.verify_crc = Pref.bool("Verify CRC-32Cs", true,
    "Compute both CRC-32Cs of every frame (turn off for very large captures)")
egrp.prefs.heuristic = Pref.bool("Detect on any TCP port", true,
    "Take a TCP or TLS stream whose first bytes are a valid edgegrasp header (magic, version 1, "
    .. "header CRC)")
egrp.prefs.tls = Pref.bool("Hand TLS streams on these ports to TLS", true,
    "A stream on one of the ports that starts with a TLS record goes to the TLS dissector; its "
    .. "decrypted application data comes back here")

---------------------------------------------------------------------------------------------------
-- Per-capture state (reset when a capture is (re)loaded)
---------------------------------------------------------------------------------------------------
local state

local function reset_state()
    state = {
        last_seq = {},      -- direction -> highest seq seen so far (first pass)
        frames = {},        -- direction -> seq -> { num, ts, key } of FRAMEs
        pings = {},         -- direction -> sent_us -> { num, ts, key } of PINGs
        limit = {},         -- direction -> { max_payload, num } the receiver announced
        notes = {},         -- PDU key -> what the first pass found (seq order, request, limit)
        responses = {},     -- PDU key of a request -> frame number of its answer
        tls = {},           -- TCP conversation -> true when it carries TLS
    }
end
reset_state()
egrp.init = reset_state

local function direction(pinfo)
    return tostring(pinfo.src) .. ":" .. tostring(pinfo.src_port) .. ">" .. tostring(pinfo.dst)
        .. ":" .. tostring(pinfo.dst_port)
end

local function reverse_direction(pinfo)
    return tostring(pinfo.dst) .. ":" .. tostring(pinfo.dst_port) .. ">" .. tostring(pinfo.src)
        .. ":" .. tostring(pinfo.src_port)
end

local function conversation(pinfo)
    local a = tostring(pinfo.src) .. ":" .. tostring(pinfo.src_port)
    local b = tostring(pinfo.dst) .. ":" .. tostring(pinfo.dst_port)
    if a < b then return a .. "|" .. b end
    return b .. "|" .. a
end

-- A time difference as NSTime, rounded to the microsecond (pinfo.abs_ts is a double: about
-- 0.2 us of resolution at today's epoch times).
local function nstime(seconds)
    if seconds < 0 then seconds = 0 end
    local us = math.floor(seconds * 1e6 + 0.5)
    return NSTime.new(math.floor(us / 1e6), (us % 1000000) * 1000)
end

---------------------------------------------------------------------------------------------------
-- A cursor over a payload: takes fields in order, remembers when the payload ran short
---------------------------------------------------------------------------------------------------
local Cursor = {}
Cursor.__index = Cursor

local function new_cursor(tvb, offset, stop, tree)
    return setmetatable({ tvb = tvb, off = offset, stop = stop, tree = tree, short = false },
        Cursor)
end

function Cursor:left()
    return self.stop - self.off
end

function Cursor:take(n)
    if self.short or n > self:left() then
        self.short = true
        return nil
    end
    if n == 0 then return nil end
    local r = self.tvb(self.off, n)
    self.off = self.off + n
    return r
end

-- An unsigned little-endian integer of n bytes (1, 2, 4, 8: UInt64 for 8) added to `tree`.
function Cursor:uint(field, n, tree)
    local r = self:take(n)
    if r == nil then return nil end
    local item = (tree or self.tree):add_le(field, r)
    if n == 8 then return r:le_uint64(), item, r end
    return r:le_uint(), item, r
end

function Cursor:int32(field, tree)
    local r = self:take(4)
    if r == nil then return nil end
    return r:le_int(), (tree or self.tree):add_le(field, r), r
end

function Cursor:f32(field, tree)
    local r = self:take(4)
    if r == nil then return nil end
    return r:le_float(), (tree or self.tree):add_le(field, r), r
end

-- A str8/str16: the length field then that many bytes of UTF-8. Returns the raw bytes and item.
function Cursor:str(field, length_field, length_size, tree)
    tree = tree or self.tree
    local n, len_item, len_range = self:uint(length_field, length_size, tree)
    if n == nil then return nil end
    if n == 0 then
        return "", tree:add(field, len_range, ""), n
    end
    if n > self:left() then
        self.short = true
        return nil, len_item, n
    end
    local r = self:take(n)
    return r:raw(), tree:add_packet_field(field, r, ENC_UTF_8), n
end

---------------------------------------------------------------------------------------------------
-- Field rules
---------------------------------------------------------------------------------------------------
local function finite(v)
    return v == v and v ~= math.huge and v ~= -math.huge
end

-- A string for a label: printable ASCII as is, any other byte as \xNN (labels must be valid
-- UTF-8; the fields themselves are added with ENC_UTF_8, which replaces invalid sequences).
local function printable(s)
    return (s:gsub("[^\32-\126]", function(c) return string.format("\\x%02x", c:byte()) end))
end

local function error_name(code)
    return ERROR_NAMES[code] or ("unknown code " .. tostring(code))
end

local function unique(list)
    local seen, out = {}, {}
    for _, v in ipairs(list) do
        if not seen[v] then
            seen[v] = true
            out[#out + 1] = v
        end
    end
    return out
end

-- ctx collects what the summary line and the proto item say about one PDU.
local function bad(ctx, item, text)
    item:add_proto_expert_info(E.bad_field, text .. ": bad_field")
    ctx.problems[#ctx.problems + 1] = "bad_field"
end

local function dims_ok(v)
    return v ~= nil and v >= 1 and v <= MAX_DIM
end

---------------------------------------------------------------------------------------------------
-- Messages (SPEC.md §5). Each returns the payload size its fields call for (nil: unknown yet)
-- and a summary for the Info column.
---------------------------------------------------------------------------------------------------
local dissect_message = {}

dissect_message[TYPE.HELLO] = function(c, ctx)
    local vmin, vmin_item = c:uint(F.hello_version_min, 2)
    local vmax = c:uint(F.hello_version_max, 2)
    if vmin ~= nil and vmax ~= nil and (vmin < 1 or vmin > vmax) then
        bad(ctx, vmin_item, string.format("version range %d..%d: needs 1 <= version_min <= "
            .. "version_max", vmin, vmax))
    end
    local id, id_item, id_len = c:str(F.hello_device_id, F.hello_device_id_length, 1)
    if id ~= nil then
        if #id < 1 or #id > MAX_DEVICE_ID or id:find("[^A-Za-z0-9._-]") then
            bad(ctx, id_item, "device_id must be 1..64 bytes of [A-Za-z0-9._-]")
        end
    end
    local model, model_item = c:uint(F.hello_model_id, 8)
    local schemes, schemes_item, schemes_range = c:uint(F.hello_schemes, 4)
    if schemes ~= nil then
        schemes_item:add_le(F.hello_schemes_latent, schemes_range)
        schemes_item:add_le(F.hello_schemes_jpeg, schemes_range)
        schemes_item:add_le(F.hello_schemes_raw, schemes_range)
        if band(schemes, 0xFFFFFFF1) ~= 0 then
            schemes_item:add_le(F.hello_schemes_other, schemes_range)
        end
        local names = {}
        for s, bit in ipairs({ 2, 4, 8 }) do
            if band(schemes, bit) ~= 0 then names[#names + 1] = SCHEME_NAMES[s] end
        end
        schemes_item:append_text(" (" .. (#names > 0 and table.concat(names, "|") or "none") .. ")")
        if schemes == 0 or band(schemes, 0xFFFFFFF1) ~= 0 then
            bad(ctx, schemes_item, "schemes must be non-zero with only bits 1..3 (LATENT, JPEG, "
                .. "RAW)")
        end
    end
    local channels, channels_item = c:uint(F.hello_latent_channels, 2)
    local downsample, downsample_item = c:uint(F.hello_downsample, 2)
    if schemes ~= nil and channels ~= nil and downsample ~= nil then
        local latent = band(schemes, 2) ~= 0
        if latent then
            if model:tonumber() == 0 then
                bad(ctx, model_item, "model_id must be non-zero when LATENT is offered")
            end
            if channels < 1 or channels > 1024 then
                bad(ctx, channels_item, "latent_channels must be 1..1024 with LATENT")
            end
            if downsample < 1 or downsample > 64 then
                bad(ctx, downsample_item, "downsample must be 1..64 with LATENT")
            end
        else
            if channels ~= 0 then
                bad(ctx, channels_item, "latent_channels must be 0 without LATENT")
            end
            if downsample ~= 0 then
                bad(ctx, downsample_item, "downsample must be 0 without LATENT")
            end
        end
    end
    local summary = ""
    if id ~= nil then summary = summary .. " device=" .. printable(id) end
    if model ~= nil then summary = summary .. " model=0x" .. model:tohex():lower() end
    return id_len and (21 + id_len) or nil, summary
end

dissect_message[TYPE.HELLO_ACK] = function(c, ctx)
    local status, status_item = c:uint(F.hello_ack_status, 2)
    if status ~= nil and ERROR_NAMES[status] == nil then
        bad(ctx, status_item, "status " .. status .. " is not an error code of SPEC.md §6")
    end
    local version, version_item = c:uint(F.hello_ack_version, 2)
    local max_payload, max_item = c:uint(F.hello_ack_max_payload, 4)
    c:uint(F.hello_ack_idle_timeout_ms, 4)
    local reason, reason_item, reason_len = c:str(F.hello_ack_reason, F.hello_ack_reason_length, 2)
    if status == 0 then
        if version == 0 then bad(ctx, version_item, "version must be non-zero when accepted") end
        if max_payload == 0 then
            bad(ctx, max_item, "max_payload must be non-zero when accepted")
        end
    end
    if max_payload ~= nil and max_payload > PAYLOAD_CEILING then
        bad(ctx, max_item, "max_payload above the 16 MiB ceiling")
    end
    if reason_len ~= nil and reason_len > MAX_REASON then
        bad(ctx, reason_item, "reason longer than 256 bytes")
    end
    ctx.accepted_max_payload = (status == 0) and max_payload or nil
    local summary = ""
    if status ~= nil then
        if status == 0 then
            summary = summary .. " accepted"
            if version ~= nil then summary = summary .. " v" .. version end
            if max_payload ~= nil then summary = summary .. " max_payload=" .. max_payload end
        else
            summary = summary .. " refused: " .. error_name(status)
            if reason ~= nil and reason ~= "" then
                summary = summary .. " \"" .. printable(reason) .. "\""
            end
        end
    end
    return reason_len and (14 + reason_len) or nil, summary
end

dissect_message[TYPE.FRAME] = function(c, ctx)
    c:uint(F.frame_capture_us, 8)
    local scheme, scheme_item = c:uint(F.frame_scheme, 1)
    local reserved, reserved_item = c:uint(F.frame_reserved, 1)
    local dims_start = c.off
    local channels, channels_item = c:uint(F.frame_channels, 2)
    local height, height_item = c:uint(F.frame_height, 2)
    local width, width_item = c:uint(F.frame_width, 2)
    local image_h, image_h_item = c:uint(F.frame_image_height, 2)
    local image_w, image_w_item = c:uint(F.frame_image_width, 2)
    local scale, scale_item = c:f32(F.frame_scale)
    local zero_point, zero_item = c:int32(F.frame_zero_point)
    local data_length, data_length_item = c:uint(F.frame_data_length, 4)

    if scheme ~= nil and SCHEME_NAMES[scheme] == nil then
        bad(ctx, scheme_item, "scheme " .. scheme .. " is not 1 LATENT, 2 JPEG or 3 RAW")
    end
    if reserved ~= nil and reserved ~= 0 then bad(ctx, reserved_item, "reserved must be 0") end
    if width ~= nil then
        c.tree:add(F.frame_shape, c.tvb(dims_start, 6),
            string.format("%dx%dx%d", channels, height, width)):set_generated()
        for _, d in ipairs({ { channels, channels_item, "channels" },
            { height, height_item, "height" }, { width, width_item, "width" } }) do
            if not dims_ok(d[1]) then bad(ctx, d[2], d[3] .. " must be 1..8192") end
        end
    end
    if image_w ~= nil then
        c.tree:add(F.frame_image_size, c.tvb(dims_start + 6, 4),
            string.format("%dx%d", image_h, image_w)):set_generated()
        if not dims_ok(image_h) then bad(ctx, image_h_item, "image_height must be 1..8192") end
        if not dims_ok(image_w) then bad(ctx, image_w_item, "image_width must be 1..8192") end
    end
    if scale ~= nil and not (finite(scale) and scale > 0) then
        bad(ctx, scale_item, "scale must be finite and > 0")
    end
    if zero_point ~= nil and zero_point ~= 0 then
        bad(ctx, zero_item, "zero_point must be 0 for every v1 scheme")
    end

    local data_raw
    if data_length ~= nil then
        local left = c:left()
        if data_length ~= left then
            data_length_item:add_proto_expert_info(E.bad_length, string.format(
                "data_length %d but %d bytes of payload remain: bad_field", data_length, left))
            ctx.problems[#ctx.problems + 1] = "bad_length"
            ctx.size_reported = true
        end
        local n = math.min(data_length, left)
        if n > 0 then
            local r = c:take(n)
            local data_item = c.tree:add(F.frame_data, r)
            if scheme == SCHEME.JPEG or scheme == SCHEME.LATENT then
                data_raw = r:raw(0, math.min(n, 2))
            end
            ctx.data_item = data_item
        end
        ctx.data_item = ctx.data_item or data_length_item
        -- Scheme rules on the data (SPEC.md §5.3), when the data is all here.
        if data_length == left then
            if scheme == SCHEME.LATENT then
                if data_length % 2 ~= 0 or data_length < 4 then
                    bad(ctx, ctx.data_item, "LATENT data (rANS stream) must have an even length "
                        .. ">= 4")
                end
            elseif scheme == SCHEME.RAW then
                if channels ~= 3 or height ~= image_h or width ~= image_w then
                    bad(ctx, channels_item, "RAW shape must be 3 x image_height x image_width")
                end
                if height ~= nil and width ~= nil and data_length ~= 3 * height * width then
                    bad(ctx, ctx.data_item, string.format("RAW data must be 3*h*w = %d bytes",
                        3 * height * width))
                end
            elseif scheme == SCHEME.JPEG then
                if channels ~= 3 then bad(ctx, channels_item, "JPEG channels must be 3") end
                if data_raw == nil or data_raw ~= "\255\216" then
                    bad(ctx, ctx.data_item, "JPEG data must start with the SOI marker FF D8")
                elseif data_length < 4 then
                    bad(ctx, ctx.data_item, "JPEG data shorter than 4 bytes (SOI and EOI)")
                end
            end
        end
    end

    local summary = ""
    if scheme ~= nil then
        summary = summary .. " " .. (SCHEME_NAMES[scheme] or ("scheme " .. scheme))
    end
    if width ~= nil then
        summary = summary .. string.format(" %dx%dx%d", channels, height, width)
    end
    if image_w ~= nil then summary = summary .. string.format(" image %dx%d", image_h, image_w) end
    if data_length ~= nil then summary = summary .. " " .. data_length .. " B" end
    return data_length and (32 + data_length) or nil, summary
end

local function dissect_grasp(c, ctx, index)
    local start = c.off
    local item = c.tree:add(F.grasp, c.tvb(start, GRASP_SIZE))
    item:add(F.grasp_index, c.tvb(start, GRASP_SIZE), index):set_generated()
    local v = {}
    local items = {}
    for _, name in ipairs({ "cx", "cy", "width", "height", "angle", "score", "box_x0", "box_y0",
        "box_x1", "box_y1" }) do
        v[name], items[name] = c:f32(F["grasp_" .. name], item)
    end
    local object_id = c:uint(F.grasp_object_id, 2, item)
    local reserved, reserved_item = c:uint(F.grasp_reserved, 2, item)
    item:set_text(string.format("Grasp %d: centre (%.2f, %.2f), %.2f x %.2f px, angle %.4f rad, "
        .. "score %.4f, object %d", index, v.cx, v.cy, v.width, v.height, v.angle, v.score,
        object_id))
    for name, value in pairs(v) do
        if not finite(value) then bad(ctx, items[name], name .. " must be finite") end
    end
    if v.width < 0 then bad(ctx, items.width, "width must be >= 0") end
    if v.height < 0 then bad(ctx, items.height, "height must be >= 0") end
    if not (v.angle >= -HALF_PI_F32 and v.angle < HALF_PI_F32) then
        bad(ctx, items.angle, "angle must be in [-pi/2, pi/2)")
    end
    if not (v.score >= 0 and v.score <= 1) then bad(ctx, items.score, "score must be in [0, 1]") end
    if v.box_x0 > v.box_x1 then bad(ctx, items.box_x1, "box_x0 must be <= box_x1") end
    if v.box_y0 > v.box_y1 then bad(ctx, items.box_y1, "box_y0 must be <= box_y1") end
    if reserved ~= 0 then bad(ctx, reserved_item, "reserved must be 0") end
end

dissect_message[TYPE.GRASPS] = function(c, ctx)
    local frame_seq = c:uint(F.grasps_frame_seq, 4)
    c:uint(F.grasps_queue_us, 4)
    c:uint(F.grasps_decode_us, 4)
    c:uint(F.grasps_detect_us, 4)
    local count, count_item = c:uint(F.grasps_count, 2)
    local reserved, reserved_item = c:uint(F.grasps_reserved, 2)
    if reserved ~= nil and reserved ~= 0 then bad(ctx, reserved_item, "reserved must be 0") end
    if count ~= nil then
        if count > MAX_GRASPS then bad(ctx, count_item, "count above 1024") end
        local whole = math.floor(c:left() / GRASP_SIZE)
        if whole ~= count or c:left() % GRASP_SIZE ~= 0 then
            count_item:add_proto_expert_info(E.bad_length, string.format(
                "count %d needs %d bytes of grasps, the payload has %d: bad_field", count,
                count * GRASP_SIZE, c:left()))
            ctx.problems[#ctx.problems + 1] = "bad_length"
            ctx.size_reported = true
        end
        for i = 0, math.min(count, whole) - 1 do
            dissect_grasp(c, ctx, i)
        end
    end
    ctx.frame_seq = frame_seq
    local summary = ""
    if frame_seq ~= nil then summary = summary .. " frame_seq=" .. frame_seq end
    if count ~= nil then
        summary = summary .. " " .. count .. (count == 1 and " grasp" or " grasps")
    end
    return count and (20 + GRASP_SIZE * count) or nil, summary
end

dissect_message[TYPE.PING] = function(c, ctx)
    ctx.sent_us = c:uint(F.ping_sent_us, 8)
    return 8, ""
end

dissect_message[TYPE.PONG] = function(c, ctx)
    ctx.echo_us = c:uint(F.pong_echo_us, 8)
    c:uint(F.pong_server_us, 8)
    return 16, ""
end

dissect_message[TYPE.ERROR] = function(c, ctx)
    local code, code_item = c:uint(F.error_code, 2)
    if code ~= nil and (code == 0 or ERROR_NAMES[code] == nil) then
        bad(ctx, code_item, "code " .. code .. " is not a non-zero error code of SPEC.md §6")
    end
    local text, text_item, text_len = c:str(F.error_text, F.error_text_length, 2)
    if text_len ~= nil and text_len > MAX_ERROR_TEXT then
        bad(ctx, text_item, "text longer than 1024 bytes")
    end
    local summary = ""
    if code ~= nil then summary = summary .. " " .. error_name(code) end
    if text ~= nil and text ~= "" then summary = summary .. " \"" .. printable(text) .. "\"" end
    return text_len and (4 + text_len) or nil, summary
end

dissect_message[TYPE.BYE] = function(c, ctx)
    local reason, reason_item = c:uint(F.bye_reason, 2)
    if reason ~= nil and ERROR_NAMES[reason] == nil then
        bad(ctx, reason_item, "reason " .. reason .. " is not an error code of SPEC.md §6")
    end
    return 2, "" .. (reason ~= nil and (" " .. error_name(reason)) or "")
end

---------------------------------------------------------------------------------------------------
-- Info column: several frames in one packet are listed one after the other
---------------------------------------------------------------------------------------------------
local function add_info(pinfo, text)
    if tostring(pinfo.cols.protocol) ~= "EDGEGRASP" then
        pinfo.cols.protocol = "EDGEGRASP"
        pinfo.cols.info = text
    else
        pinfo.cols.info:append(", " .. text)
    end
end

---------------------------------------------------------------------------------------------------
-- Session tracking (first pass: computed; later passes: read back)
---------------------------------------------------------------------------------------------------
local function track(pinfo, ctx, msg_type, seq, payload_length)
    local dir = direction(pinfo)
    local key = table.concat({ pinfo.number, dir, msg_type, seq, payload_length }, "/")
    if pinfo.visited then
        return state.notes[key] or {}, key
    end
    local note = {}
    local last = state.last_seq[dir]
    if last ~= nil and seq <= last then note.seq_after = last end
    -- §7.1/7.2: one HELLO (and one HELLO_ACK) per connection, before anything else.
    if last ~= nil and (msg_type == TYPE.HELLO or msg_type == TYPE.HELLO_ACK) then
        note.late_hello = true
    end
    if last == nil or seq > last then state.last_seq[dir] = seq end

    local limit = state.limit[dir]
    if limit ~= nil and payload_length > limit.max_payload then note.limit = limit end

    local rev = reverse_direction(pinfo)
    if msg_type == TYPE.FRAME then
        state.frames[dir] = state.frames[dir] or {}
        state.frames[dir][seq] = { num = pinfo.number, ts = pinfo.abs_ts, key = key }
    elseif msg_type == TYPE.PING and ctx.sent_us ~= nil then
        state.pings[dir] = state.pings[dir] or {}
        state.pings[dir][tostring(ctx.sent_us)] =
            { num = pinfo.number, ts = pinfo.abs_ts, key = key }
    elseif msg_type == TYPE.GRASPS and ctx.frame_seq ~= nil then
        local req = state.frames[rev] and state.frames[rev][ctx.frame_seq]
        if req ~= nil then
            note.request = req
            state.responses[req.key] = pinfo.number
        end
    elseif msg_type == TYPE.PONG and ctx.echo_us ~= nil then
        local req = state.pings[rev] and state.pings[rev][tostring(ctx.echo_us)]
        if req ~= nil then
            note.request = req
            state.responses[req.key] = pinfo.number
        end
    elseif msg_type == TYPE.HELLO_ACK and ctx.accepted_max_payload ~= nil then
        -- The server's limit applies to what it receives: the other direction.
        state.limit[rev] = { max_payload = ctx.accepted_max_payload, num = pinfo.number }
    end
    state.notes[key] = note
    return note, key
end

---------------------------------------------------------------------------------------------------
-- One frame (or, after a fatal header error, the undecodable rest of the segment)
---------------------------------------------------------------------------------------------------
-- kind: "ok" (complete frame), "untrusted" (bad header CRC: no reassembly), "fatal" (bad framing
-- version or length above the ceiling: the rest of the segment), "garbage" (bad magic),
-- "fragment" (an incomplete frame that cannot be reassembled).
local function dissect_pdu(tvb, pinfo, tree, kind)
    local len = tvb:len()
    local root = tree:add(egrp, tvb())
    local ctx = { problems = {} }

    if kind == "garbage" then
        local m = math.min(4, len)
        local item = root:add(F.magic, tvb(0, m))
        item:add_proto_expert_info(E.bad_magic, string.format(
            "stream bytes %s are not the magic EGRP (no resynchronisation): bad_magic",
            tostring(tvb(0, m):bytes())))
        if len > m then
            root:add(F.undecoded, tvb(m, len - m))
        end
        local text = string.format("[bad_magic: %d bytes not decoded]", len)
        root:append_text(", " .. text)
        add_info(pinfo, text)
        return
    end

    local htree = root:add(tvb(0, math.min(HEADER_SIZE, len)), "Header")
    local magic_item = htree:add(F.magic, tvb(0, 4))
    magic_item:append_text(" (\"EGRP\")")
    if len < HEADER_SIZE then
        -- Only a fragment of a header (no reassembly possible).
        htree:add_proto_expert_info(E.incomplete, string.format(
            "only %d of the 24 header bytes", len))
        add_info(pinfo, "[incomplete header]")
        return
    end

    local version = tvb(4, 1):uint()
    local version_item = htree:add(F.version, tvb(4, 1))
    local msg_type = tvb(5, 1):uint()
    local type_item = htree:add(F.type, tvb(5, 1))
    local flags = tvb(6, 2):le_uint()
    local flags_item = htree:add_le(F.flags, tvb(6, 2))
    local seq = tvb(8, 4):le_uint()
    htree:add_le(F.seq, tvb(8, 4))
    local payload_length = tvb(12, 4):le_uint()
    local length_item = htree:add_le(F.payload_length, tvb(12, 4))
    local payload_crc = tvb(16, 4):le_uint()
    local payload_crc_item = htree:add_le(F.payload_crc, tvb(16, 4))
    local header_crc = tvb(20, 4):le_uint()
    local header_crc_item = htree:add_le(F.header_crc, tvb(20, 4))

    local name = TYPE_NAMES[msg_type] or ("type " .. msg_type)
    root:append_text(", " .. name .. " seq=" .. seq)

    -- §3, in the receiver's order: magic (done), version, header CRC, type, flags, length.
    local header_ok = true
    if version ~= FRAMING_VERSION then
        version_item:add_proto_expert_info(E.bad_version, "framing version " .. version
            .. " (expected 1): unsupported_version")
        ctx.problems[#ctx.problems + 1] = "unsupported_version"
        header_ok = false
    end

    if egrp.prefs.verify_crc then
        local computed = crc32c(tvb, 0, 20)
        if computed == header_crc then
            header_crc_item:append_text(" [correct]")
            header_crc_item:add(F.header_crc_status, tvb(20, 4), CRC_GOOD):set_generated()
        else
            header_crc_item:append_text(string.format(" [incorrect, should be 0x%08x]", computed))
            header_crc_item:add(F.header_crc_status, tvb(20, 4), CRC_BAD):set_generated()
            header_crc_item:add(F.header_crc_computed, tvb(20, 4), computed):set_generated()
            header_crc_item:add_proto_expert_info(E.bad_header_crc, string.format(
                "header CRC-32C 0x%08x, computed 0x%08x: bad_header_crc", header_crc, computed))
            ctx.problems[#ctx.problems + 1] = "bad_header_crc"
            header_ok = false
        end
    else
        header_crc_item:add(F.header_crc_status, tvb(20, 4), CRC_UNVERIFIED):set_generated()
    end

    if TYPE_NAMES[msg_type] == nil then
        type_item:add_proto_expert_info(E.bad_type, "type " .. msg_type .. " not in 1..8: bad_type")
        ctx.problems[#ctx.problems + 1] = "bad_type"
    end
    if flags ~= 0 then
        flags_item:add_proto_expert_info(E.bad_flags, string.format(
            "flags 0x%04x: reserved, must be 0: bad_flags", flags))
        ctx.problems[#ctx.problems + 1] = "bad_flags"
    end
    if payload_length > PAYLOAD_CEILING then
        length_item:add_proto_expert_info(E.too_large, string.format(
            "payload_length %d above the 16 MiB ceiling (16777216): too_large", payload_length))
        ctx.problems[#ctx.problems + 1] = "too_large"
        header_ok = false
    end

    local have = len - HEADER_SIZE
    local complete = kind == "ok" or (kind == "untrusted" and have >= payload_length)
    if kind == "fatal" then
        -- The receiver stops at this header: what follows is not framed by it.
        if have > 0 then root:add(F.undecoded, tvb(HEADER_SIZE, have)) end
        payload_crc_item:add(F.payload_crc_status, tvb(16, 4), CRC_UNVERIFIED):set_generated()
        local text = name .. " seq=" .. seq .. " [" .. table.concat(unique(ctx.problems), ", ")
            .. "]"
        add_info(pinfo, text)
        return
    end

    -- Payload CRC (§3): of the payload bytes, 0 for an empty payload.
    if complete and egrp.prefs.verify_crc then
        local computed = crc32c(tvb, HEADER_SIZE, payload_length)
        if computed == payload_crc then
            payload_crc_item:append_text(" [correct]")
            payload_crc_item:add(F.payload_crc_status, tvb(16, 4), CRC_GOOD):set_generated()
        else
            payload_crc_item:append_text(string.format(" [incorrect, should be 0x%08x]", computed))
            payload_crc_item:add(F.payload_crc_status, tvb(16, 4), CRC_BAD):set_generated()
            payload_crc_item:add(F.payload_crc_computed, tvb(16, 4), computed):set_generated()
            payload_crc_item:add_proto_expert_info(E.bad_payload_crc, string.format(
                "payload CRC-32C 0x%08x, computed 0x%08x: bad_payload_crc", payload_crc, computed))
            ctx.problems[#ctx.problems + 1] = "bad_payload_crc"
        end
    else
        payload_crc_item:add(F.payload_crc_status, tvb(16, 4), CRC_UNVERIFIED):set_generated()
    end

    local avail = math.min(have, payload_length)
    if not complete then
        root:add_proto_expert_info(E.incomplete, string.format(
            "%d of the %d payload bytes are here", avail, payload_length))
        ctx.problems[#ctx.problems + 1] = "incomplete"
    end

    local summary = ""
    local dissector = dissect_message[msg_type]
    if dissector == nil then
        if avail > 0 then root:add(F.payload, tvb(HEADER_SIZE, avail)) end
    else
        local mtree = root:add(tvb(HEADER_SIZE, avail > 0 and avail or 0), name)
        local c = new_cursor(tvb, HEADER_SIZE, HEADER_SIZE + avail, mtree)
        local expected
        expected, summary = dissector(c, ctx)
        if complete and not ctx.size_reported then
            if c.short or c:left() > 0 or (expected ~= nil and expected ~= payload_length) then
                local want
                if FIXED_SIZE[msg_type] ~= nil then
                    want = string.format("%s has exactly %d", name, FIXED_SIZE[msg_type])
                elseif expected ~= nil then
                    want = string.format("its fields call for %d", expected)
                else
                    want = string.format("%s needs at least %d", name, MIN_SIZE[msg_type])
                end
                local msg = string.format("%s payload of %d byte%s, %s: bad_field", name,
                    payload_length, payload_length == 1 and "" or "s", want)
                if not c.short and c:left() > 0 then
                    local t = root:add(F.trailing, tvb(c.off, c:left()))
                    t:add_proto_expert_info(E.bad_length, msg)
                else
                    length_item:add_proto_expert_info(E.bad_length, msg)
                end
                ctx.problems[#ctx.problems + 1] = "bad_length"
            end
        end
    end

    -- Session rules (§7) and request/response links.
    if header_ok or kind == "untrusted" then
        local note, key = track(pinfo, ctx, msg_type, seq, payload_length)
        if note.seq_after ~= nil then
            root:add_proto_expert_info(E.seq_order, string.format(
                "seq %d after seq %d in this direction: unexpected_message", seq, note.seq_after))
            ctx.problems[#ctx.problems + 1] = "seq_order"
        elseif seq == 0 then
            root:add_proto_expert_info(E.seq_order,
                "seq 0: a direction's seq starts at 1 or above: unexpected_message")
            ctx.problems[#ctx.problems + 1] = "seq_order"
        end
        if note.late_hello then
            root:add_proto_expert_info(E.unexpected, string.format(
                "%s after other frames in this direction (one per connection, first): "
                .. "unexpected_message", name))
            ctx.problems[#ctx.problems + 1] = "unexpected"
        end
        if note.limit ~= nil then
            length_item:add_proto_expert_info(E.above_limit, string.format(
                "payload_length %d above the max_payload %d of the HELLO_ACK in frame %d: "
                .. "too_large", payload_length, note.limit.max_payload, note.limit.num))
            ctx.problems[#ctx.problems + 1] = "above_limit"
        end
        if note.request ~= nil then
            root:add(F.request_in, note.request.num):set_generated()
            root:add(F.time, nstime(pinfo.abs_ts - note.request.ts)):set_generated()
        end
        local response = state.responses[key]
        if response ~= nil then root:add(F.response_in, response):set_generated() end
    end

    local text = name .. " seq=" .. seq .. summary
    if #ctx.problems > 0 then
        text = text .. " [" .. table.concat(unique(ctx.problems), ", ") .. "]"
    end
    root:set_text(DESCRIPTION .. ", " .. text)
    add_info(pinfo, text)
end

---------------------------------------------------------------------------------------------------
-- Framing: how long is the frame at `offset`? (nil, bytes still needed) when it is not all here.
---------------------------------------------------------------------------------------------------
local function frame_extent(tvb, offset)
    local remaining = tvb:len() - offset
    local m = math.min(4, remaining)
    if tvb:raw(offset, m) ~= MAGIC:sub(1, m) then return remaining, "garbage" end
    -- A partial header: one more segment (asking for the exact rest would make TCP list the
    -- next segment twice in the reassembly).
    if remaining < HEADER_SIZE then return nil, DESEGMENT_ONE_MORE_SEGMENT or 0x0fffffff end
    if tvb(offset + 4, 1):uint() ~= FRAMING_VERSION then return remaining, "fatal" end
    local payload_length = tvb(offset + 12, 4):le_uint()
    if payload_length > PAYLOAD_CEILING then return remaining, "fatal" end
    if egrp.prefs.verify_crc and crc32c(tvb, offset, 20) ~= tvb(offset + 20, 4):le_uint() then
        -- The length is not to be trusted: no reassembly, take what is here of it.
        return math.min(remaining, HEADER_SIZE + payload_length), "untrusted"
    end
    if remaining < HEADER_SIZE + payload_length then
        return nil, HEADER_SIZE + payload_length - remaining
    end
    return HEADER_SIZE + payload_length, "ok"
end

local function dissect_stream(tvb, pinfo, tree)
    local total = tvb:len()
    local offset = 0
    while offset < total do
        local len, kind = frame_extent(tvb, offset)
        if len == nil then
            if pinfo.can_desegment > 0 then
                pinfo.desegment_offset = offset
                pinfo.desegment_len = kind
                return total
            end
            len, kind = total - offset, "fragment"
        end
        dissect_pdu(tvb(offset, len):tvb(), pinfo, tree, kind)
        offset = offset + len
    end
    return total
end

---------------------------------------------------------------------------------------------------
-- Entry points
---------------------------------------------------------------------------------------------------
local tls_handle
do
    local ok, h = pcall(Dissector.get, "tls")
    if ok then tls_handle = h end
end
local tls_depth = 0 -- > 0 while the TLS dissector runs on our behalf (it may call us back)

local function looks_like_tls(tvb)
    if tvb:len() < 3 then return false end
    local content_type, major, minor = tvb(0, 1):uint(), tvb(1, 1):uint(), tvb(2, 1):uint()
    return content_type >= 20 and content_type <= 23 and major == 3 and minor <= 4
end

local function starts_with_magic(tvb)
    return tvb:len() >= 4 and tvb:raw(0, 4) == MAGIC
end

function egrp.dissector(tvb, pinfo, tree)
    if tls_depth == 0 and tls_handle ~= nil and egrp.prefs.tls and not starts_with_magic(tvb) then
        local conv = conversation(pinfo)
        if state.tls[conv] or looks_like_tls(tvb) then
            state.tls[conv] = true
            -- TCP offers reassembly to the dissector right above it only (can_desegment is
            -- decremented per call): pass that offer on to TLS, whose records span segments.
            local can_desegment = pinfo.can_desegment
            if can_desegment > 0 then pinfo.can_desegment = can_desegment + 1 end
            tls_depth = tls_depth + 1
            local ok, result = pcall(tls_handle.call, tls_handle, tvb, pinfo, tree)
            tls_depth = tls_depth - 1
            pinfo.can_desegment = can_desegment
            if not ok then error(result) end
            return result
        end
    end
    return dissect_stream(tvb, pinfo, tree)
end

local function valid_header_start(tvb)
    if tvb:len() < HEADER_SIZE or not starts_with_magic(tvb) then return false end
    if tvb(4, 1):uint() ~= FRAMING_VERSION then return false end
    local t = tvb(5, 1):uint()
    if TYPE_NAMES[t] == nil then return false end
    return crc32c(tvb, 0, 20) == tvb(20, 4):le_uint()
end

local function heuristic_tcp(tvb, pinfo, tree)
    if not egrp.prefs.heuristic or not valid_header_start(tvb) then return false end
    pinfo.conversation = egrp -- the rest of this TCP stream comes straight to us
    dissect_stream(tvb, pinfo, tree)
    return true
end

local function heuristic_tls(tvb, pinfo, tree)
    if not egrp.prefs.heuristic or not valid_header_start(tvb) then return false end
    dissect_stream(tvb, pinfo, tree)
    return true
end

local tcp_table = DissectorTable.get("tcp.port")
local tls_table
do
    local ok, t = pcall(DissectorTable.get, "tls.port")
    if ok and t ~= nil then tls_table = t end
end

local registered_ports = ""
local function register_ports(ports)
    if ports == registered_ports then return end
    if registered_ports ~= "" then
        tcp_table:remove(registered_ports, egrp)
        if tls_table then tls_table:remove(registered_ports, egrp) end
    end
    if ports ~= "" then
        tcp_table:add(ports, egrp)
        if tls_table then tls_table:add(ports, egrp) end
    end
    registered_ports = ports
end

register_ports(DEFAULT_PORTS)
-- "Decode As" lists us for TCP and TLS ports whatever the preference holds.
pcall(function() tcp_table:add_for_decode_as(egrp) end)
if tls_table then pcall(function() tls_table:add_for_decode_as(egrp) end) end
egrp:register_heuristic("tcp", heuristic_tcp)
pcall(function() egrp:register_heuristic("tls", heuristic_tls) end)

function egrp.prefs_changed()
    register_ports(tostring(egrp.prefs.ports))
end
