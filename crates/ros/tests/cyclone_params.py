"""A parameter client as rmw_cyclonedds_cpp puts it on the wire, from Cyclone DDS's Python
binding: each request is the 16-byte header rmw_cyclonedds prepends (the client's id, a
sequence number) followed by the `rcl_interfaces` request, on `rq/<node>/<srv>Request`, and
each reply is expected with the same header on `rr/<node>/<srv>Reply`. Gets `frame` and
`query_cost`, sets `query_cost` to 2.5 and `frame` to `odom`, gets them again, and prints
one JSON report (with how many requests had to be sent again). Exit 1 on time-out."""

import json
import sys
import time
from dataclasses import dataclass, field

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int64, sequence, uint8, uint64
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

SRV = "rcl_interfaces::srv::dds_::"


@dataclass
class ParameterValue(IdlStruct, typename="rcl_interfaces::msg::dds_::ParameterValue_"):
    type: uint8 = 0
    bool_value: bool = False
    integer_value: int64 = 0
    double_value: float64 = 0.0
    string_value: str = ""
    byte_array_value: sequence[uint8] = field(default_factory=list)
    bool_array_value: sequence[bool] = field(default_factory=list)
    integer_array_value: sequence[int64] = field(default_factory=list)
    double_array_value: sequence[float64] = field(default_factory=list)
    string_array_value: sequence[str] = field(default_factory=list)


@dataclass
class Parameter(IdlStruct, typename="rcl_interfaces::msg::dds_::Parameter_"):
    name: str = ""
    value: ParameterValue = field(default_factory=ParameterValue)


@dataclass
class SetParametersResult(IdlStruct, typename="rcl_interfaces::msg::dds_::SetParametersResult_"):
    successful: bool = False
    reason: str = ""


@dataclass
class GetRequest(IdlStruct, typename=SRV + "GetParameters_Request_"):
    client: uint64 = 0
    seq: int64 = 0
    names: sequence[str] = field(default_factory=list)


@dataclass
class GetResponse(IdlStruct, typename=SRV + "GetParameters_Response_"):
    client: uint64 = 0
    seq: int64 = 0
    values: sequence[ParameterValue] = field(default_factory=list)


@dataclass
class SetRequest(IdlStruct, typename=SRV + "SetParameters_Request_"):
    client: uint64 = 0
    seq: int64 = 0
    parameters: sequence[Parameter] = field(default_factory=list)


@dataclass
class SetResponse(IdlStruct, typename=SRV + "SetParameters_Response_"):
    client: uint64 = 0
    seq: int64 = 0
    results: sequence[SetParametersResult] = field(default_factory=list)


CLIENT = 0x0123456789ABCDEF


def main():
    domain, node, timeout = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
    dp = DomainParticipant(domain)
    qos = Qos(Policy.Reliability.Reliable(1_000_000_000), Policy.Durability.Volatile,
              Policy.History.KeepLast(10))

    def service(name, req, resp):
        w = DataWriter(dp, Topic(dp, f"rq{node}/{name}Request", req), qos=qos)
        r = DataReader(dp, Topic(dp, f"rr{node}/{name}Reply", resp), qos=qos)
        return w, r

    get = service("get_parameters", GetRequest, GetResponse)
    setp = service("set_parameters", SetRequest, SetResponse)
    deadline = time.time() + timeout
    t0 = time.time()
    while not all(len(w.get_matched_subscriptions()) and len(r.get_matched_publications())
                  for w, r in (get, setp)):
        if time.time() > deadline:
            print(json.dumps({"error": "services not matched"}))
            sys.exit(1)
        time.sleep(0.05)
    report = {"discovery_s": round(time.time() - t0, 2)}
    seq = [0]

    def call(svc, make):
        # Discovery is asymmetric: our writer can match the service's reader before the
        # service has matched our writer (or its reply writer our reader), and a volatile
        # request or reply sent in between is lost. So, as a client would, the same request
        # (same sequence number) is sent again each second without a reply, up to five times;
        # every request here is idempotent, and a repeated reply is told apart by its number.
        w, r = svc
        seq[0] += 1
        request = make(seq[0])
        sent = 0
        end = time.time() + 5
        while time.time() < end:
            if sent == 0 or time.time() > next_send:
                w.write(request)
                sent += 1
                next_send = time.time() + 1.0
            for s in r.take(N=16):
                if s.client == CLIENT and s.seq == seq[0]:
                    report["resent"] = report.get("resent", 0) + sent - 1
                    return s
            time.sleep(0.01)
        print(json.dumps({"error": f"no reply to request {seq[0]} (sent {sent} times)",
                          **report}))
        sys.exit(1)

    def values(s):
        return [[v.type, v.string_value if v.type == 4 else v.double_value] for v in s.values]

    names = ["frame", "query_cost"]
    report["get"] = values(call(get, lambda n: GetRequest(client=CLIENT, seq=n, names=names)))
    sets = [Parameter("query_cost", ParameterValue(type=3, double_value=2.5)),
            Parameter("frame", ParameterValue(type=4, string_value="odom"))]
    res = call(setp, lambda n: SetRequest(client=CLIENT, seq=n, parameters=sets))
    report["set"] = [{"successful": x.successful, "reason": x.reason} for x in res.results]
    report["after"] = values(call(get, lambda n: GetRequest(client=CLIENT, seq=n, names=names)))
    print(json.dumps(report), flush=True)


if __name__ == "__main__":
    main()
