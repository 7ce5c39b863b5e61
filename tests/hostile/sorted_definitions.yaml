# Issue 8: the number of definitions is unbounded; 300 decisions (computed every frame),
# each sorting 10,000 items, share one frame's budget.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
define:
  items: range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000)
  d0:
    choose: {a: len(sorted(items)), b: 1}
  d1:
    choose: {a: len(sorted(items)), b: 1}
  d2:
    choose: {a: len(sorted(items)), b: 1}
  d3:
    choose: {a: len(sorted(items)), b: 1}
  d4:
    choose: {a: len(sorted(items)), b: 1}
  d5:
    choose: {a: len(sorted(items)), b: 1}
  d6:
    choose: {a: len(sorted(items)), b: 1}
  d7:
    choose: {a: len(sorted(items)), b: 1}
  d8:
    choose: {a: len(sorted(items)), b: 1}
  d9:
    choose: {a: len(sorted(items)), b: 1}
  d10:
    choose: {a: len(sorted(items)), b: 1}
  d11:
    choose: {a: len(sorted(items)), b: 1}
  d12:
    choose: {a: len(sorted(items)), b: 1}
  d13:
    choose: {a: len(sorted(items)), b: 1}
  d14:
    choose: {a: len(sorted(items)), b: 1}
  d15:
    choose: {a: len(sorted(items)), b: 1}
  d16:
    choose: {a: len(sorted(items)), b: 1}
  d17:
    choose: {a: len(sorted(items)), b: 1}
  d18:
    choose: {a: len(sorted(items)), b: 1}
  d19:
    choose: {a: len(sorted(items)), b: 1}
  d20:
    choose: {a: len(sorted(items)), b: 1}
  d21:
    choose: {a: len(sorted(items)), b: 1}
  d22:
    choose: {a: len(sorted(items)), b: 1}
  d23:
    choose: {a: len(sorted(items)), b: 1}
  d24:
    choose: {a: len(sorted(items)), b: 1}
  d25:
    choose: {a: len(sorted(items)), b: 1}
  d26:
    choose: {a: len(sorted(items)), b: 1}
  d27:
    choose: {a: len(sorted(items)), b: 1}
  d28:
    choose: {a: len(sorted(items)), b: 1}
  d29:
    choose: {a: len(sorted(items)), b: 1}
  d30:
    choose: {a: len(sorted(items)), b: 1}
  d31:
    choose: {a: len(sorted(items)), b: 1}
  d32:
    choose: {a: len(sorted(items)), b: 1}
  d33:
    choose: {a: len(sorted(items)), b: 1}
  d34:
    choose: {a: len(sorted(items)), b: 1}
  d35:
    choose: {a: len(sorted(items)), b: 1}
  d36:
    choose: {a: len(sorted(items)), b: 1}
  d37:
    choose: {a: len(sorted(items)), b: 1}
  d38:
    choose: {a: len(sorted(items)), b: 1}
  d39:
    choose: {a: len(sorted(items)), b: 1}
  d40:
    choose: {a: len(sorted(items)), b: 1}
  d41:
    choose: {a: len(sorted(items)), b: 1}
  d42:
    choose: {a: len(sorted(items)), b: 1}
  d43:
    choose: {a: len(sorted(items)), b: 1}
  d44:
    choose: {a: len(sorted(items)), b: 1}
  d45:
    choose: {a: len(sorted(items)), b: 1}
  d46:
    choose: {a: len(sorted(items)), b: 1}
  d47:
    choose: {a: len(sorted(items)), b: 1}
  d48:
    choose: {a: len(sorted(items)), b: 1}
  d49:
    choose: {a: len(sorted(items)), b: 1}
  d50:
    choose: {a: len(sorted(items)), b: 1}
  d51:
    choose: {a: len(sorted(items)), b: 1}
  d52:
    choose: {a: len(sorted(items)), b: 1}
  d53:
    choose: {a: len(sorted(items)), b: 1}
  d54:
    choose: {a: len(sorted(items)), b: 1}
  d55:
    choose: {a: len(sorted(items)), b: 1}
  d56:
    choose: {a: len(sorted(items)), b: 1}
  d57:
    choose: {a: len(sorted(items)), b: 1}
  d58:
    choose: {a: len(sorted(items)), b: 1}
  d59:
    choose: {a: len(sorted(items)), b: 1}
  d60:
    choose: {a: len(sorted(items)), b: 1}
  d61:
    choose: {a: len(sorted(items)), b: 1}
  d62:
    choose: {a: len(sorted(items)), b: 1}
  d63:
    choose: {a: len(sorted(items)), b: 1}
  d64:
    choose: {a: len(sorted(items)), b: 1}
  d65:
    choose: {a: len(sorted(items)), b: 1}
  d66:
    choose: {a: len(sorted(items)), b: 1}
  d67:
    choose: {a: len(sorted(items)), b: 1}
  d68:
    choose: {a: len(sorted(items)), b: 1}
  d69:
    choose: {a: len(sorted(items)), b: 1}
  d70:
    choose: {a: len(sorted(items)), b: 1}
  d71:
    choose: {a: len(sorted(items)), b: 1}
  d72:
    choose: {a: len(sorted(items)), b: 1}
  d73:
    choose: {a: len(sorted(items)), b: 1}
  d74:
    choose: {a: len(sorted(items)), b: 1}
  d75:
    choose: {a: len(sorted(items)), b: 1}
  d76:
    choose: {a: len(sorted(items)), b: 1}
  d77:
    choose: {a: len(sorted(items)), b: 1}
  d78:
    choose: {a: len(sorted(items)), b: 1}
  d79:
    choose: {a: len(sorted(items)), b: 1}
  d80:
    choose: {a: len(sorted(items)), b: 1}
  d81:
    choose: {a: len(sorted(items)), b: 1}
  d82:
    choose: {a: len(sorted(items)), b: 1}
  d83:
    choose: {a: len(sorted(items)), b: 1}
  d84:
    choose: {a: len(sorted(items)), b: 1}
  d85:
    choose: {a: len(sorted(items)), b: 1}
  d86:
    choose: {a: len(sorted(items)), b: 1}
  d87:
    choose: {a: len(sorted(items)), b: 1}
  d88:
    choose: {a: len(sorted(items)), b: 1}
  d89:
    choose: {a: len(sorted(items)), b: 1}
  d90:
    choose: {a: len(sorted(items)), b: 1}
  d91:
    choose: {a: len(sorted(items)), b: 1}
  d92:
    choose: {a: len(sorted(items)), b: 1}
  d93:
    choose: {a: len(sorted(items)), b: 1}
  d94:
    choose: {a: len(sorted(items)), b: 1}
  d95:
    choose: {a: len(sorted(items)), b: 1}
  d96:
    choose: {a: len(sorted(items)), b: 1}
  d97:
    choose: {a: len(sorted(items)), b: 1}
  d98:
    choose: {a: len(sorted(items)), b: 1}
  d99:
    choose: {a: len(sorted(items)), b: 1}
  d100:
    choose: {a: len(sorted(items)), b: 1}
  d101:
    choose: {a: len(sorted(items)), b: 1}
  d102:
    choose: {a: len(sorted(items)), b: 1}
  d103:
    choose: {a: len(sorted(items)), b: 1}
  d104:
    choose: {a: len(sorted(items)), b: 1}
  d105:
    choose: {a: len(sorted(items)), b: 1}
  d106:
    choose: {a: len(sorted(items)), b: 1}
  d107:
    choose: {a: len(sorted(items)), b: 1}
  d108:
    choose: {a: len(sorted(items)), b: 1}
  d109:
    choose: {a: len(sorted(items)), b: 1}
  d110:
    choose: {a: len(sorted(items)), b: 1}
  d111:
    choose: {a: len(sorted(items)), b: 1}
  d112:
    choose: {a: len(sorted(items)), b: 1}
  d113:
    choose: {a: len(sorted(items)), b: 1}
  d114:
    choose: {a: len(sorted(items)), b: 1}
  d115:
    choose: {a: len(sorted(items)), b: 1}
  d116:
    choose: {a: len(sorted(items)), b: 1}
  d117:
    choose: {a: len(sorted(items)), b: 1}
  d118:
    choose: {a: len(sorted(items)), b: 1}
  d119:
    choose: {a: len(sorted(items)), b: 1}
  d120:
    choose: {a: len(sorted(items)), b: 1}
  d121:
    choose: {a: len(sorted(items)), b: 1}
  d122:
    choose: {a: len(sorted(items)), b: 1}
  d123:
    choose: {a: len(sorted(items)), b: 1}
  d124:
    choose: {a: len(sorted(items)), b: 1}
  d125:
    choose: {a: len(sorted(items)), b: 1}
  d126:
    choose: {a: len(sorted(items)), b: 1}
  d127:
    choose: {a: len(sorted(items)), b: 1}
  d128:
    choose: {a: len(sorted(items)), b: 1}
  d129:
    choose: {a: len(sorted(items)), b: 1}
  d130:
    choose: {a: len(sorted(items)), b: 1}
  d131:
    choose: {a: len(sorted(items)), b: 1}
  d132:
    choose: {a: len(sorted(items)), b: 1}
  d133:
    choose: {a: len(sorted(items)), b: 1}
  d134:
    choose: {a: len(sorted(items)), b: 1}
  d135:
    choose: {a: len(sorted(items)), b: 1}
  d136:
    choose: {a: len(sorted(items)), b: 1}
  d137:
    choose: {a: len(sorted(items)), b: 1}
  d138:
    choose: {a: len(sorted(items)), b: 1}
  d139:
    choose: {a: len(sorted(items)), b: 1}
  d140:
    choose: {a: len(sorted(items)), b: 1}
  d141:
    choose: {a: len(sorted(items)), b: 1}
  d142:
    choose: {a: len(sorted(items)), b: 1}
  d143:
    choose: {a: len(sorted(items)), b: 1}
  d144:
    choose: {a: len(sorted(items)), b: 1}
  d145:
    choose: {a: len(sorted(items)), b: 1}
  d146:
    choose: {a: len(sorted(items)), b: 1}
  d147:
    choose: {a: len(sorted(items)), b: 1}
  d148:
    choose: {a: len(sorted(items)), b: 1}
  d149:
    choose: {a: len(sorted(items)), b: 1}
  d150:
    choose: {a: len(sorted(items)), b: 1}
  d151:
    choose: {a: len(sorted(items)), b: 1}
  d152:
    choose: {a: len(sorted(items)), b: 1}
  d153:
    choose: {a: len(sorted(items)), b: 1}
  d154:
    choose: {a: len(sorted(items)), b: 1}
  d155:
    choose: {a: len(sorted(items)), b: 1}
  d156:
    choose: {a: len(sorted(items)), b: 1}
  d157:
    choose: {a: len(sorted(items)), b: 1}
  d158:
    choose: {a: len(sorted(items)), b: 1}
  d159:
    choose: {a: len(sorted(items)), b: 1}
  d160:
    choose: {a: len(sorted(items)), b: 1}
  d161:
    choose: {a: len(sorted(items)), b: 1}
  d162:
    choose: {a: len(sorted(items)), b: 1}
  d163:
    choose: {a: len(sorted(items)), b: 1}
  d164:
    choose: {a: len(sorted(items)), b: 1}
  d165:
    choose: {a: len(sorted(items)), b: 1}
  d166:
    choose: {a: len(sorted(items)), b: 1}
  d167:
    choose: {a: len(sorted(items)), b: 1}
  d168:
    choose: {a: len(sorted(items)), b: 1}
  d169:
    choose: {a: len(sorted(items)), b: 1}
  d170:
    choose: {a: len(sorted(items)), b: 1}
  d171:
    choose: {a: len(sorted(items)), b: 1}
  d172:
    choose: {a: len(sorted(items)), b: 1}
  d173:
    choose: {a: len(sorted(items)), b: 1}
  d174:
    choose: {a: len(sorted(items)), b: 1}
  d175:
    choose: {a: len(sorted(items)), b: 1}
  d176:
    choose: {a: len(sorted(items)), b: 1}
  d177:
    choose: {a: len(sorted(items)), b: 1}
  d178:
    choose: {a: len(sorted(items)), b: 1}
  d179:
    choose: {a: len(sorted(items)), b: 1}
  d180:
    choose: {a: len(sorted(items)), b: 1}
  d181:
    choose: {a: len(sorted(items)), b: 1}
  d182:
    choose: {a: len(sorted(items)), b: 1}
  d183:
    choose: {a: len(sorted(items)), b: 1}
  d184:
    choose: {a: len(sorted(items)), b: 1}
  d185:
    choose: {a: len(sorted(items)), b: 1}
  d186:
    choose: {a: len(sorted(items)), b: 1}
  d187:
    choose: {a: len(sorted(items)), b: 1}
  d188:
    choose: {a: len(sorted(items)), b: 1}
  d189:
    choose: {a: len(sorted(items)), b: 1}
  d190:
    choose: {a: len(sorted(items)), b: 1}
  d191:
    choose: {a: len(sorted(items)), b: 1}
  d192:
    choose: {a: len(sorted(items)), b: 1}
  d193:
    choose: {a: len(sorted(items)), b: 1}
  d194:
    choose: {a: len(sorted(items)), b: 1}
  d195:
    choose: {a: len(sorted(items)), b: 1}
  d196:
    choose: {a: len(sorted(items)), b: 1}
  d197:
    choose: {a: len(sorted(items)), b: 1}
  d198:
    choose: {a: len(sorted(items)), b: 1}
  d199:
    choose: {a: len(sorted(items)), b: 1}
  d200:
    choose: {a: len(sorted(items)), b: 1}
  d201:
    choose: {a: len(sorted(items)), b: 1}
  d202:
    choose: {a: len(sorted(items)), b: 1}
  d203:
    choose: {a: len(sorted(items)), b: 1}
  d204:
    choose: {a: len(sorted(items)), b: 1}
  d205:
    choose: {a: len(sorted(items)), b: 1}
  d206:
    choose: {a: len(sorted(items)), b: 1}
  d207:
    choose: {a: len(sorted(items)), b: 1}
  d208:
    choose: {a: len(sorted(items)), b: 1}
  d209:
    choose: {a: len(sorted(items)), b: 1}
  d210:
    choose: {a: len(sorted(items)), b: 1}
  d211:
    choose: {a: len(sorted(items)), b: 1}
  d212:
    choose: {a: len(sorted(items)), b: 1}
  d213:
    choose: {a: len(sorted(items)), b: 1}
  d214:
    choose: {a: len(sorted(items)), b: 1}
  d215:
    choose: {a: len(sorted(items)), b: 1}
  d216:
    choose: {a: len(sorted(items)), b: 1}
  d217:
    choose: {a: len(sorted(items)), b: 1}
  d218:
    choose: {a: len(sorted(items)), b: 1}
  d219:
    choose: {a: len(sorted(items)), b: 1}
  d220:
    choose: {a: len(sorted(items)), b: 1}
  d221:
    choose: {a: len(sorted(items)), b: 1}
  d222:
    choose: {a: len(sorted(items)), b: 1}
  d223:
    choose: {a: len(sorted(items)), b: 1}
  d224:
    choose: {a: len(sorted(items)), b: 1}
  d225:
    choose: {a: len(sorted(items)), b: 1}
  d226:
    choose: {a: len(sorted(items)), b: 1}
  d227:
    choose: {a: len(sorted(items)), b: 1}
  d228:
    choose: {a: len(sorted(items)), b: 1}
  d229:
    choose: {a: len(sorted(items)), b: 1}
  d230:
    choose: {a: len(sorted(items)), b: 1}
  d231:
    choose: {a: len(sorted(items)), b: 1}
  d232:
    choose: {a: len(sorted(items)), b: 1}
  d233:
    choose: {a: len(sorted(items)), b: 1}
  d234:
    choose: {a: len(sorted(items)), b: 1}
  d235:
    choose: {a: len(sorted(items)), b: 1}
  d236:
    choose: {a: len(sorted(items)), b: 1}
  d237:
    choose: {a: len(sorted(items)), b: 1}
  d238:
    choose: {a: len(sorted(items)), b: 1}
  d239:
    choose: {a: len(sorted(items)), b: 1}
  d240:
    choose: {a: len(sorted(items)), b: 1}
  d241:
    choose: {a: len(sorted(items)), b: 1}
  d242:
    choose: {a: len(sorted(items)), b: 1}
  d243:
    choose: {a: len(sorted(items)), b: 1}
  d244:
    choose: {a: len(sorted(items)), b: 1}
  d245:
    choose: {a: len(sorted(items)), b: 1}
  d246:
    choose: {a: len(sorted(items)), b: 1}
  d247:
    choose: {a: len(sorted(items)), b: 1}
  d248:
    choose: {a: len(sorted(items)), b: 1}
  d249:
    choose: {a: len(sorted(items)), b: 1}
  d250:
    choose: {a: len(sorted(items)), b: 1}
  d251:
    choose: {a: len(sorted(items)), b: 1}
  d252:
    choose: {a: len(sorted(items)), b: 1}
  d253:
    choose: {a: len(sorted(items)), b: 1}
  d254:
    choose: {a: len(sorted(items)), b: 1}
  d255:
    choose: {a: len(sorted(items)), b: 1}
  d256:
    choose: {a: len(sorted(items)), b: 1}
  d257:
    choose: {a: len(sorted(items)), b: 1}
  d258:
    choose: {a: len(sorted(items)), b: 1}
  d259:
    choose: {a: len(sorted(items)), b: 1}
  d260:
    choose: {a: len(sorted(items)), b: 1}
  d261:
    choose: {a: len(sorted(items)), b: 1}
  d262:
    choose: {a: len(sorted(items)), b: 1}
  d263:
    choose: {a: len(sorted(items)), b: 1}
  d264:
    choose: {a: len(sorted(items)), b: 1}
  d265:
    choose: {a: len(sorted(items)), b: 1}
  d266:
    choose: {a: len(sorted(items)), b: 1}
  d267:
    choose: {a: len(sorted(items)), b: 1}
  d268:
    choose: {a: len(sorted(items)), b: 1}
  d269:
    choose: {a: len(sorted(items)), b: 1}
  d270:
    choose: {a: len(sorted(items)), b: 1}
  d271:
    choose: {a: len(sorted(items)), b: 1}
  d272:
    choose: {a: len(sorted(items)), b: 1}
  d273:
    choose: {a: len(sorted(items)), b: 1}
  d274:
    choose: {a: len(sorted(items)), b: 1}
  d275:
    choose: {a: len(sorted(items)), b: 1}
  d276:
    choose: {a: len(sorted(items)), b: 1}
  d277:
    choose: {a: len(sorted(items)), b: 1}
  d278:
    choose: {a: len(sorted(items)), b: 1}
  d279:
    choose: {a: len(sorted(items)), b: 1}
  d280:
    choose: {a: len(sorted(items)), b: 1}
  d281:
    choose: {a: len(sorted(items)), b: 1}
  d282:
    choose: {a: len(sorted(items)), b: 1}
  d283:
    choose: {a: len(sorted(items)), b: 1}
  d284:
    choose: {a: len(sorted(items)), b: 1}
  d285:
    choose: {a: len(sorted(items)), b: 1}
  d286:
    choose: {a: len(sorted(items)), b: 1}
  d287:
    choose: {a: len(sorted(items)), b: 1}
  d288:
    choose: {a: len(sorted(items)), b: 1}
  d289:
    choose: {a: len(sorted(items)), b: 1}
  d290:
    choose: {a: len(sorted(items)), b: 1}
  d291:
    choose: {a: len(sorted(items)), b: 1}
  d292:
    choose: {a: len(sorted(items)), b: 1}
  d293:
    choose: {a: len(sorted(items)), b: 1}
  d294:
    choose: {a: len(sorted(items)), b: 1}
  d295:
    choose: {a: len(sorted(items)), b: 1}
  d296:
    choose: {a: len(sorted(items)), b: 1}
  d297:
    choose: {a: len(sorted(items)), b: 1}
  d298:
    choose: {a: len(sorted(items)), b: 1}
  d299:
    choose: {a: len(sorted(items)), b: 1}
situations:
  - name: always
    tasks:
      - role: marker
        at: (0, 0)
